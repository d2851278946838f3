//! The viewer's camera controls as plain changes to `CameraParams`, the same values the
//! render flags set (--yaw, --pitch, --zoom, --pan, --camera): whatever the mouse does, the
//! view stays one `gbshade render` can frame from the command line.

use gbshade::scene::{CameraParams, Projection};

/// Degrees of orbit per pixel dragged.
pub const ORBIT_DEGREES_PER_PIXEL: f32 = 0.5;
/// Zoom factor per wheel line.
pub const ZOOM_PER_LINE: f32 = 1.1;
/// --pitch's range (params/table.rs).
const PITCH_LIMIT: f32 = 89.0;
/// --zoom's range.
const ZOOM_RANGE: (f32, f32) = (0.01, 100.0);
/// --pan's range.
const PAN_LIMIT: f32 = 100.0;
/// Room around the bounding sphere at zoom 1 (scene::camera's MARGIN): the image's
/// height spans about 2 * MARGIN / zoom radii at the target.
const MARGIN: f32 = 1.1;

/// Orbits by `dx` degrees of yaw and `dy` of pitch (dragging right turns the model right,
/// dragging down tips its top toward the viewer). Yaw wraps into [-180, 180).
pub fn orbit(camera: &mut CameraParams, dx: f32, dy: f32) {
    camera.yaw = (camera.yaw - dx + 180.0).rem_euclid(360.0) - 180.0;
    camera.pitch = (camera.pitch + dy).clamp(-PITCH_LIMIT, PITCH_LIMIT);
}

/// Moves the target by a drag of (`dx`, `dy`) pixels in an image `height` pixels tall, so
/// the model follows the cursor at its centre's depth.
pub fn pan_pixels(camera: &mut CameraParams, dx: f32, dy: f32, height: u32) {
    let radii_per_pixel = 2.0 * MARGIN / camera.zoom / height.max(1) as f32;
    pan(camera, -dx * radii_per_pixel, dy * radii_per_pixel);
}

/// Moves the target by (`dx`, `dy`) radii along the view's right and up (--pan's units).
pub fn pan(camera: &mut CameraParams, dx: f32, dy: f32) {
    camera.pan[0] = (camera.pan[0] + dx).clamp(-PAN_LIMIT, PAN_LIMIT);
    camera.pan[1] = (camera.pan[1] + dy).clamp(-PAN_LIMIT, PAN_LIMIT);
}

/// Multiplies the zoom by `factor`, within --zoom's range.
pub fn zoom(camera: &mut CameraParams, factor: f32) {
    camera.zoom = (camera.zoom * factor).clamp(ZOOM_RANGE.0, ZOOM_RANGE.1);
}

/// Switches between the perspective and the orthographic camera.
pub fn toggle_projection(camera: &mut CameraParams) {
    camera.projection = match camera.projection {
        Projection::Perspective => Projection::Ortho,
        Projection::Ortho => Projection::Perspective,
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orbit_turns_wraps_and_stops_at_the_poles() {
        let mut c = CameraParams::default();
        orbit(&mut c, 30.0, 10.0);
        assert_eq!((c.yaw, c.pitch), (-30.0, 10.0));
        orbit(&mut c, 170.0, 200.0);
        assert_eq!((c.yaw, c.pitch), (160.0, 89.0), "yaw wraps into [-180, 180), pitch stops at 89");
        orbit(&mut c, 0.0, -400.0);
        assert_eq!(c.pitch, -89.0);
    }

    #[test]
    fn pan_follows_the_cursor_and_scales_with_zoom() {
        let mut c = CameraParams::default();
        pan_pixels(&mut c, 300.0, -150.0, 600);
        // Dragging right moves the target left (the model follows the cursor right); up moves it down.
        assert!((c.pan[0] + 1.1).abs() < 1e-6 && (c.pan[1] + 0.55).abs() < 1e-6, "{:?}", c.pan);
        let mut zoomed = CameraParams { zoom: 2.0, ..Default::default() };
        pan_pixels(&mut zoomed, 300.0, 0.0, 600);
        assert!((zoomed.pan[0] + 0.55).abs() < 1e-6, "twice the zoom, half the pan");
        pan(&mut zoomed, 1000.0, 0.0);
        assert_eq!(zoomed.pan[0], 100.0);
    }

    #[test]
    fn zoom_multiplies_within_range_and_o_toggles() {
        let mut c = CameraParams::default();
        zoom(&mut c, ZOOM_PER_LINE * ZOOM_PER_LINE);
        assert!((c.zoom - 1.21).abs() < 1e-6);
        zoom(&mut c, 1e6);
        assert_eq!(c.zoom, 100.0);
        toggle_projection(&mut c);
        assert_eq!(c.projection, Projection::Ortho);
        toggle_projection(&mut c);
        assert_eq!(c.projection, Projection::Perspective);
    }
}
