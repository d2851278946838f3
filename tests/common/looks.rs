//! How much of a style's range a render uses (tests/techniques/default_looks.rs asserts it on a
//! builtin model; examples/default_looks.rs measures it on the scans): Gooch's tone on
//! each side of the mid tone, and the share of the cartoon's bands.

use gbshade::params::RenderParams;
use gbshade::RenderOutput;
use glam::Vec3;

/// Gooch: the shares of covered pixels whose colour lies on the cool side and on the warm
/// side of the mid tone, t' = 0.5 on the line from k_cool to k_warm (the colour projected
/// onto that line: the specular highlight, added on top, moves a pixel warmward).
pub fn gooch_sides(out: &RenderOutput, p: &RenderParams) -> (f64, f64) {
    let st = &p.style;
    let kd = Vec3::from(p.material.diffuse);
    let cool = Vec3::from(st.gooch_cool) + st.gooch_alpha * kd;
    let warm = Vec3::from(st.gooch_warm) + st.gooch_beta * kd;
    let axis = warm - cool;
    let color = out.color_linear.as_ref().expect("float buffers read back");
    let g = out.normal_depth.as_ref().expect("float buffers read back");
    let (mut covered, mut below, mut above) = (0usize, 0usize, 0usize);
    for (c, t) in color.chunks_exact(4).zip(g.chunks_exact(4)) {
        if t[3] <= 0.0 {
            continue;
        }
        covered += 1;
        let tone = (Vec3::new(c[0], c[1], c[2]) - cool).dot(axis) / axis.length_squared();
        if tone < 0.5 {
            below += 1;
        } else if tone > 0.5 {
            above += 1;
        }
    }
    let n = covered.max(1) as f64;
    (below as f64 / n, above as f64 / n)
}

/// The cartoon: the share of covered pixels in each band, darkest first (Q_L + 1 of them:
/// floor(0.5 + Q_L rho_d^r) for the shading normal n' and the first light, the band eq.
/// 13 quantizes to before any scaling).
pub fn toon_bands(out: &RenderOutput, p: &RenderParams) -> Vec<f64> {
    let levels = p.style.toon_levels as usize;
    let l = Vec3::from(p.lights_in_use()[0].direction);
    let n = out.enhanced.as_ref().expect("float buffers read back");
    let mut bands = vec![0usize; levels + 1];
    let mut covered = 0usize;
    for t in n.chunks_exact(4) {
        if t[3] <= 0.0 {
            continue;
        }
        covered += 1;
        let rho = Vec3::new(t[0], t[1], t[2]).normalize_or_zero().dot(l).max(0.0);
        let band = (0.5 + levels as f32 * rho.powf(p.style.toon_power)).floor() as usize;
        bands[band.min(levels)] += 1;
    }
    bands.iter().map(|&b| b as f64 / covered.max(1) as f64).collect()
}
