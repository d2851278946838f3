//! The parameters whose value is one of a few named choices (clap value-enums): the
//! technique, the style, the normal mode, the curvature estimator, the toon and Gooch
//! orders, the pass layout, with the indices the shaders take.

use crate::shader_constants as sc;

/// Which shading technique runs (SPEC sections 5 and 7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
#[repr(u32)]
pub enum Technique {
    /// The original shading: n' = n, P = 0; the enhancement passes do not run.
    None,
    /// Normal enhancement only (Cignoni et al. 2005, screen-space): n' sharpened by eq. 6
    /// with --sigma and --sharpen, whatever --normal-mode says; P = 0.
    Normal = sc::TECHNIQUE_NORMAL,
    /// Radiance Scaling (Vergne et al. 2010): curvature of the unenhanced normals, each
    /// lobe's reflectance scaled by sigma around the fixed point --rs-alpha.
    Rs = sc::TECHNIQUE_RS,
    /// Geometry-based Shading: enhanced normals and curvature-based reflectance scaling.
    Gbs = sc::TECHNIQUE_GBS,
    /// Light warping (Vergne et al. 2009): the curvature of the unenhanced normals turns
    /// each light (diffuse) and half vector (specular) in the plane of the view and the
    /// dominant curvature direction, so the shading varies faster across a feature.
    #[serde(rename = "light-warping")]
    LightWarping = sc::TECHNIQUE_LIGHT_WARPING,
    /// Exaggerated shading (Rusinkiewicz, Burns, DeCarlo 2006), in screen space: the
    /// G-buffer normals blurred at several scales, at each scale the light moved into the
    /// tangent plane of the next coarser one, a clamped half-Lambertian term per scale,
    /// summed with the scale weights; its own diffuse model (--style phong and the views of
    /// normals and depth).
    Exaggerated = sc::TECHNIQUE_EXAGGERATED,
    /// 3D unsharp masking (Ritschel et al. 2008), screen space: the shaded radiance L plus
    /// --unsharp-gain times its high frequencies L - G*L, G a depth-aware Gaussian of
    /// --unsharp-sigma pixels over the surface; the normals and reflectances are the
    /// original shading's. Lighting styles only (phong, toon, gooch).
    UnsharpRadiance = sc::TECHNIQUE_UNSHARP_RADIANCE,
    /// 3D gradient enhancement (Zhao and Liu 2014), screen space: the shaded radiance's
    /// gradients amplified by 1 + --gradient-gain w, w = tanh(--gradient-scale |n_q - n_p|)
    /// the normal's change across each pixel link, then integrated back into an image by a
    /// screened Poisson solve on the GPU (--gradient-cycles multigrid V-cycles, anchored to
    /// the radiance by --gradient-anchor). Lighting styles only; the frame is not tiled.
    Gradient = sc::TECHNIQUE_GRADIENT,
}

/// What the shading pass draws: a lighting style or a view of an intermediate buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
#[repr(u32)]
pub enum Style {
    /// Blinn-Phong (eq. 12).
    Phong = sc::STYLE_PHONG,
    /// Cartoon shading (eq. 13).
    Toon = sc::STYLE_TOON,
    /// Gooch cool-to-warm shading (eq. 14).
    Gooch = sc::STYLE_GOOCH,
    /// The G-buffer normals as colours (n * 0.5 + 0.5).
    Normals = sc::STYLE_NORMALS,
    /// The enhanced normals n' as colours.
    EnhancedNormals = sc::STYLE_ENHANCED_NORMALS,
    /// Signed curvature k: convex blue, planar yellow, concave red (Fig. 3).
    Curvature = sc::STYLE_CURVATURE,
    /// Linear depth, near white to far black.
    Depth = sc::STYLE_DEPTH,
    /// The curvature's first term k_u on k's colour scale: tanh(s_k k_u).
    CurvatureU = sc::STYLE_CURVATURE_U,
    /// The second term k_v, as k_u.
    CurvatureV = sc::STYLE_CURVATURE_V,
    /// The discontinuity weight w of k, black (0, across a depth jump) to white (1).
    CurvatureWeight = sc::STYLE_CURVATURE_WEIGHT,
    /// The blurred normals n_s as colours (n_s * 0.5 + 0.5, as stored: not renormalized).
    BlurredNormals = sc::STYLE_BLURRED_NORMALS,
    /// The mesh's own k1 + k2 as the G-buffer draws it (what --estimator mesh and blend
    /// read), per pixel on k's colour scale: tanh(s_k (k1 + k2) pixel size).
    MeshCurvature = sc::STYLE_MESH_CURVATURE,
}

impl Style {
    /// The shading pass's specialization constant STYLE (STYLE_* in src/shader_constants.rs).
    pub fn index(self) -> u32 {
        self as u32
    }

    /// A view of the curvature buffer (k or one of its terms): the curvature pass runs
    /// for it whatever the technique.
    pub fn views_curvature(self) -> bool {
        matches!(self, Style::Curvature | Style::CurvatureU | Style::CurvatureV | Style::CurvatureWeight)
    }

    /// A view of k's terms (k_u, k_v, w): the shading reads the whole curvature buffer
    /// (k, k_u, k_v, w), not k alone.
    pub fn views_curvature_terms(self) -> bool {
        matches!(self, Style::CurvatureU | Style::CurvatureV | Style::CurvatureWeight)
    }

    /// The view of n_s: the enhancement stores the blurred normals (as for the read-back)
    /// and the shading reads them.
    pub fn views_blurred_normals(self) -> bool {
        self == Style::BlurredNormals
    }

    /// The view of the mesh's own curvature: the G-buffer draws it whatever the estimator.
    pub fn views_mesh_curvature(self) -> bool {
        self == Style::MeshCurvature
    }
}

impl Technique {
    /// The shading pass's specialization constant TECHNIQUE (TECHNIQUE_*).
    pub fn index(self) -> u32 {
        self as u32
    }

    /// Works on the shaded image (the post-shading stage, frame.rs), so only the lighting
    /// styles make sense under it: a buffer view is a picture of a buffer, not a radiance.
    pub fn post_shades(self) -> bool {
        matches!(self, Technique::UnsharpRadiance | Technique::Gradient)
    }
}

impl Style {
    /// A lighting style (Blinn-Phong, cartoon, Gooch), not a view of a buffer.
    pub fn lights(self) -> bool {
        matches!(self, Style::Phong | Style::Toon | Style::Gooch)
    }
}

/// How the normal field is changed before curvature and shading (SPEC section 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
#[repr(u32)]
pub enum NormalMode {
    /// n' = n.
    None = sc::NORMAL_NONE,
    /// n' = normalize(n_s), eq. 5.
    Smooth = sc::NORMAL_SMOOTH,
    /// n' = normalize(n + lambda_n (n - n_s)), eq. 6 (unsharp masking).
    Sharpen = sc::NORMAL_SHARPEN,
}

impl NormalMode {
    /// The uniform block's mode.x (NORMAL_* in src/shader_constants.rs).
    pub fn index(self) -> u32 {
        self as u32
    }
}

/// The curvature estimator: what the curvature pass measures (SPEC sections 4 and 9). Each
/// writes the same outputs, (k, k_u, k_v, w) with k_u + k_v per pixel (negative convex),
/// so each feeds the same shading.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
#[repr(u32)]
pub enum Estimator {
    /// The paper's (Algorithm 1): the Hessian of the depth slope D = -n'_xy / n'_z, by the
    /// separable derivative filter. Under an orthographic camera this is the Hessian of the
    /// view-space height field, not the surface's curvature (sphere: -R^2/h^3, -1/h).
    Hessian = sc::ESTIMATOR_HESSIAN,
    /// Radiance Scaling's descriptor as MeshLab computes it: the same filter on the softened
    /// slope -n'_xy / n'_z^0.4, with the depth-jump weight.
    Rs = sc::ESTIMATOR_RS,
    /// Minus the screen-space divergence of the view-space normal's n'_xy, by the same
    /// separable filter: exactly k1 + k2 (twice the mean curvature) per pixel under an
    /// orthographic camera, and defined at grazing angles (no division by n'_z).
    Divergence = sc::ESTIMATOR_DIVERGENCE,
    /// The shape operator fitted by least squares to dN against dP over the r x r
    /// neighbourhood (view-space positions from the depth): principal curvatures in view
    /// units, exact under perspective too, then per pixel like the others.
    ShapeOperator = sc::ESTIMATOR_SHAPE_OPERATOR,
    /// The mesh's own k1 + k2 per vertex (cotangent Laplacian, src/scene/mesh_curvature.rs),
    /// carried through the G-buffer and averaged over the kernel's footprint on screen: the
    /// paper's "conventional" curvature (Fig. 12), which does not degrade at grazing angles
    /// or near silhouettes; the normal enhancement does not change it.
    Mesh = sc::ESTIMATOR_MESH,
    /// hessian where the surface faces the camera and the filter stays on it, the mesh's
    /// own k1 + k2 (smoothed over the whole footprint) at grazing angles and near
    /// silhouettes, where screen-space differentiation fails: k1 + k2 = b hessian +
    /// (1 - b) mesh, b = smoothstep(0.3, 0.5, n'_z) smoothstep(0.6, 1, w).
    Blend = sc::ESTIMATOR_BLEND,
}

impl Estimator {
    /// Every estimator, in the order `--help` lists them.
    pub const ALL: [Estimator; 6] = [
        Estimator::Hessian,
        Estimator::Rs,
        Estimator::Divergence,
        Estimator::ShapeOperator,
        Estimator::Mesh,
        Estimator::Blend,
    ];

    /// The curvature shaders' specialization constant ESTIMATOR (ESTIMATOR_* in src/shader_constants.rs).
    pub fn index(self) -> u32 {
        self as u32
    }

    /// The share of the derivative kernel's footprint the mesh's own curvature is smoothed
    /// over along the surface (scene::mesh_curvature::smoothing_radius): the whole of it for
    /// blend, which reads the channel at the pixel; half for mesh, whose pass averages the
    /// other half on screen.
    pub fn mesh_smoothing_share(self) -> f32 {
        match self {
            Estimator::Blend => 1.0,
            _ => 0.5,
        }
    }

    /// Computed by the separable pair curvature_h, curvature_v (which the fused layout
    /// can fold into the shading pass).
    pub fn separable(self) -> bool {
        matches!(self, Estimator::Hessian | Estimator::Rs | Estimator::Divergence | Estimator::Blend)
    }

    /// Gives the principal direction u as well as k (every estimator but mesh, which
    /// averages the mesh's k1 + k2 alone): light warping needs it.
    pub fn has_direction(self) -> bool {
        !matches!(self, Estimator::Mesh)
    }

    /// Reads the mesh's own curvature, drawn by the G-buffer into its second attachment.
    pub fn uses_mesh_curvature(self) -> bool {
        matches!(self, Estimator::Mesh | Estimator::Blend)
    }

    /// Differentiates n'_xy / n'_z, so grazing normals are left out (--nz-min).
    pub fn divides_by_nz(self) -> bool {
        matches!(self, Estimator::Hessian | Estimator::Rs | Estimator::Blend)
    }
}

/// When the cartoon quantization happens relative to the reflectance scaling.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ToonOrder {
    /// Quantize, then scale (eq. 13 as written): the bands shade with curvature.
    QuantizeFirst,
    /// Scale, then quantize: hard bands whose borders move with curvature.
    ScaleFirst,
}

/// Which end of Gooch's tone scale the light falls on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum GoochOrder {
    /// Warm toward the light, cool away from it (Gooch et al. 1998; Real-Time Rendering).
    WarmLit,
    /// Eq. 14 as the paper prints it: cool at full light, warm away from it (the lit side
    /// renders darker than the unlit side, and brightening a tone cools it).
    Eq14AsPrinted,
}

/// How the frame's passes are laid out (the same technique either way; tests hold the two
/// equal within stated tolerances).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum PassLayout {
    /// One pass per step of the technique, each timed on its own: blur_h, blur_v+enhance,
    /// curvature_h, curvature_v, shade.
    Staged,
    /// The vertical half of the curvature fused into the shading pass: one full-image pass
    /// fewer.
    Fused,
}

/// Which of a model file's axes points up (`--up`): glTF's is +y, and so is gbshade's view;
/// CAD STL files and many OBJ and PLY scans have +z. The model is turned so that this axis
/// is +y, by a proper rotation (no mirror, so the triangles' winding is kept); for +z and
/// -z the file's -y or +y, Z-up tools' front, then faces the camera (+z).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
pub enum Up {
    /// +x is up.
    #[value(name = "x")]
    #[serde(rename = "x")]
    X,
    /// +y is up (glTF's convention; the file as it is).
    #[value(name = "y")]
    #[serde(rename = "y")]
    Y,
    /// +z is up (CAD, many scans): turned -90 degrees about x.
    #[value(name = "z")]
    #[serde(rename = "z")]
    Z,
    /// -x is up.
    #[value(name = "-x")]
    #[serde(rename = "-x")]
    NegX,
    /// -y is up (turned 180 degrees about z).
    #[value(name = "-y")]
    #[serde(rename = "-y")]
    NegY,
    /// -z is up: turned 90 degrees about x.
    #[value(name = "-z")]
    #[serde(rename = "-z")]
    NegZ,
}

impl Up {
    /// `v` in the model's own axes turned so that this axis is +y.
    pub fn turn(self, v: glam::Vec3) -> glam::Vec3 {
        let glam::Vec3 { x, y, z } = v;
        match self {
            Up::Y => v,
            Up::Z => glam::Vec3::new(x, z, -y),
            Up::NegZ => glam::Vec3::new(x, -z, y),
            Up::X => glam::Vec3::new(-y, x, z),
            Up::NegX => glam::Vec3::new(y, -x, z),
            Up::NegY => glam::Vec3::new(-x, -y, z),
        }
    }

    /// `mesh` turned so that this axis is up (positions, normals and the origin).
    pub fn orient(self, mut mesh: crate::scene::Mesh) -> crate::scene::Mesh {
        if self == Up::Y {
            return mesh;
        }
        for p in mesh.positions.iter_mut() {
            *p = self.turn(*p);
        }
        for n in mesh.normals.iter_mut() {
            *n = self.turn(*n);
        }
        let o = self.turn(mesh.origin.as_vec3());
        mesh.origin = o.as_dvec3();
        mesh
    }
}
