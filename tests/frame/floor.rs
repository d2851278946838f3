//! The floor pass (passes/floor.rs) runs under validation for every shape it tries and
//! reports a positive time for each, the fastest as the floor. (It measures; it asserts
//! no speed.)

use crate::common;

use gbshade::passes::floor::SHAPES;

#[test]
fn the_floor_tries_every_shape_and_keeps_the_fastest() {
    let mut renderer = common::renderer();
    let floor = renderer.measure_floor(320, 240, 3, 1).unwrap();
    assert_eq!(floor.tried.len(), SHAPES.len());
    assert!(floor.tried.iter().all(|(_, ms)| *ms > 0.0), "{:?}", floor.tried);
    let fastest = floor.tried.iter().map(|(_, ms)| *ms).fold(f64::INFINITY, f64::min);
    assert_eq!(floor.ms.median, fastest);
    assert!(floor.tried.iter().any(|(shape, ms)| *shape == floor.shape && *ms == fastest));
    eprintln!("floor at 320x240: {:?}", floor);
    common::finish(renderer);
}
