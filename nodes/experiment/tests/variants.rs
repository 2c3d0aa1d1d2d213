//! The world variants of config/variants/: each loads on top of config/ctf.yaml, changes
//! only the world, and a bad value in a variant is refused with the variant's name.

use eslas_experiment::config::{load_layer_configs, load_layer_configs_layered};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn every_variant_loads_over_the_base_world_and_changes_only_the_world() {
    let base_path = root().join("config/ctf.yaml");
    let base = load_layer_configs(&base_path).expect("config/ctf.yaml");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(root().join("config/variants")).expect("config/variants") {
        let path = entry.expect("entry").path();
        if path.extension().and_then(|e| e.to_str()) != Some("yaml") {
            continue;
        }
        let (cfg, unused) =
            load_layer_configs_layered(&[base_path.as_path(), path.as_path()]).expect("variant");
        assert!(unused.is_empty(), "{}: {unused:?}", path.display());
        assert_ne!(
            format!("{:?}", cfg.world),
            format!("{:?}", base.world),
            "{} changes nothing",
            path.display()
        );
        assert_eq!(format!("{:?}", cfg.amaf), format!("{:?}", base.amaf));
        assert_eq!(
            format!("{:?}", cfg.strategy),
            format!("{:?}", base.strategy)
        );
        names.push(path.file_stem().unwrap().to_string_lossy().to_string());
    }
    names.sort();
    // the suite issue #30 asks for
    for want in [
        "arena8",
        "goal_other_side",
        "heavy_puck",
        "noise3x",
        "random_starts",
        "slow_robot",
    ] {
        assert!(names.iter().any(|n| n == want), "missing variant {want}");
    }
    let (arena, _) = load_layer_configs_layered(&[
        base_path.as_path(),
        root().join("config/variants/arena8.yaml").as_path(),
    ])
    .expect("arena8");
    assert_eq!(arena.world.arena_width_m, 8.0);
    assert_eq!(arena.world.goal_x_m, 2.5);
    // everything else from the base file
    assert_eq!(arena.world.max_speed_mps, base.world.max_speed_mps);
}

#[test]
fn a_bad_value_in_a_variant_is_refused_with_its_file() {
    let dir = std::env::temp_dir().join(format!("eslas-variant-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let bad = dir.join("bad.yaml");
    std::fs::write(
        &bad,
        "eslas_sim:\n  ros__parameters:\n    arena_width_m: -3.0\n",
    )
    .expect("write");
    let base_path = root().join("config/ctf.yaml");
    let err = load_layer_configs_layered(&[base_path.as_path(), bad.as_path()])
        .expect_err("refused")
        .to_string();
    assert!(err.contains("arena_width_m"), "{err}");
    assert!(err.contains("bad.yaml"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
