//! "Copy as command": the `gbshade render` command line of the viewer's current state, the
//! parameter table printed back as flags (params/table.rs `flags`), so that rendering it
//! frames the image the window shows.

use gbshade::params::{table, RenderParams};

/// The command's words, unquoted: the model, the size, the lights and background when not
/// the defaults, and every parameter of the table that differs from its default.
pub fn render_words(model: &str, params: &RenderParams) -> Vec<String> {
    let defaults = RenderParams::default();
    let mut words = vec!["gbshade".to_string(), "render".into(), model.to_string()];
    words.extend(["--size".into(), format!("{}x{}", params.width, params.height)]);
    if params.lights != defaults.lights {
        for light in &params.lights {
            let d = light.direction.map(|c| c.to_string()).join(",");
            let c = light.color.map(|c| c.to_string()).join(",");
            words.extend(["--light".into(), format!("{d}:{c}")]);
        }
    }
    if params.background != defaults.background {
        words.extend(["--background".into(), params.background.map(|c| c.to_string()).join(",")]);
    }
    for (flag, value) in table::flags(params) {
        words.extend([flag.to_string(), value]);
    }
    words
}

/// The command as one line a POSIX shell reads back into the same words.
pub fn render_command(model: &str, params: &RenderParams) -> String {
    render_words(model, params).iter().map(|w| quote(w)).collect::<Vec<_>>().join(" ")
}

/// A word quoted for the shell where it needs it.
fn quote(word: &str) -> String {
    let plain = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.' | '/' | ',' | ':' | '+' | '='));
    if plain {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::args::SceneArgs;
    use clap::Parser;
    use gbshade::params::{Style, Technique};
    use gbshade::scene::{DirectionalLight, Projection};

    /// What `gbshade render` makes of the words.
    fn parsed(words: &[String]) -> RenderParams {
        let cli = crate::Cli::try_parse_from(words).expect("the printed command parses");
        let crate::Command::Render(args) = cli.command else { panic!("not a render command") };
        let scene: &SceneArgs = &args.scene;
        let mut params = scene.params((1, 1));
        args.technique.apply(&mut params);
        params
    }

    #[test]
    fn the_printed_command_renders_the_same_parameters() {
        let mut p = RenderParams { width: 640, height: 360, ..Default::default() };
        p.camera.yaw = -37.25;
        p.camera.pitch = 12.000001;
        p.camera.zoom = 1.331;
        p.camera.pan = [0.123_456_79, -0.5];
        p.camera.projection = Projection::Ortho;
        p.style.style = Style::Toon;
        p.technique = Technique::Rs;
        p.enhancement.kernel = 7;
        p.enhancement.depth_aware_blur = false;
        p.material.diffuse = [0.1, 0.2, 1.0 / 3.0];
        p.background = [0.0, 0.5, 1.0, 0.25];
        p.lights = vec![DirectionalLight { direction: [0.6, 0.0, 0.8], color: [2.0, 1.0, 0.5] }];
        let words = render_words("models/my dragon.glb", &p);
        assert_eq!(serde_json::to_value(parsed(&words)).unwrap(), serde_json::to_value(&p).unwrap());
        assert!(render_command("models/my dragon.glb", &p).contains("'models/my dragon.glb'"));
    }

    #[test]
    fn defaults_print_no_flags_but_the_size() {
        let p = RenderParams::default();
        assert_eq!(render_words("builtin:relief", &p), ["gbshade", "render", "builtin:relief", "--size", "800x600"]);
        assert_eq!(
            serde_json::to_value(parsed(&render_words("builtin:relief", &p))).unwrap(),
            serde_json::to_value(&p).unwrap()
        );
    }
}
