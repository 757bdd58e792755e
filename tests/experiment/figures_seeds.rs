//! The figure study over seeds (issue 19): `visuomotor figures` runs each figure scenario once
//! per seed of its `[figures] seeds` and gives every claim as the mean and 95% interval, with
//! the per-seed values in report.md. Tested on a small, short scenario set.

use crate::common::{self, bin};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use visuomotor::study::{FigureOptions, figures};

/// The eight figure scenarios, short and kinematic, with the seeds of the real ones (Fig. 8 and
/// tight cooperation start at 2, Fig. 9 at 3: run k takes the k-th seed of each).
fn write_scenarios(dir: &Path) {
    let common = "trials = 80\nrig = \"kinematic\"\n";
    let files = [
        (
            "fig7-neural-gas",
            "seed = 1\nfine_moves = 3\noracle = true\nsnapshots = [80]\n[learner]\nunits = 30\n\
             [[events]]\nkind = \"segment\"\nat_step = 40\nsegment = \"tool\"\ndelta_mm = 100.0\n\
             [evaluation]\nevery = 20\ntargets = 15\n[figures]\nseeds = [1, 2, 3]\n",
        ),
        (
            "fig10-extended-som",
            "seed = 1\nfine_moves = 3\n[learner]\nalgorithm = \"extended_som\"\nlattice = [3, 3, 3]\n\
             [[events]]\nkind = \"segment\"\nat_step = 40\nsegment = \"tool\"\ndelta_mm = 100.0\n\
             [figures]\nseeds = [1, 2, 3]\n",
        ),
        (
            "fig8-collective",
            "seed = 2\n[learner]\nunits = 30\n[figures]\nseeds = [2, 3, 4]\n",
        ),
        (
            "fig8-independent",
            "seed = 2\n[learner]\nunits = 30\nlambda_prime = { initial = 0.0, final = 0.0 }\n\
             [figures]\nseeds = [2, 3, 4]\n",
        ),
        (
            "fig9-units",
            "seed = 3\nfine_moves = 3\n[learner]\nunits = 30\n[sweep]\nkey = \"learner.units\"\n\
             values = [10, 30]\n[figures]\nseeds = [3, 4, 5]\n",
        ),
        (
            "fig9-units-initial",
            "seed = 3\nfine_moves = 3\n[learner]\nunits = 30\nscale_lambda_with_n = true\n\
             scale_lambda_final = false\n[sweep]\nkey = \"learner.units\"\nvalues = [10, 30]\n\
             [figures]\nseeds = [3, 4, 5]\n",
        ),
        (
            "fig7-centroid",
            "seed = 1\nfine_moves = 3\noracle = true\n[learner]\nunits = 30\n\
             [cameras.detector]\nmethod = \"centroid\"\n\
             [[events]]\nkind = \"segment\"\nat_step = 40\nsegment = \"tool\"\ndelta_mm = 100.0\n\
             [figures]\nseeds = [1, 2, 3]\n",
        ),
        (
            "tight-cooperation",
            "seed = 2\n[learner]\nunits = 30\noutput_learning = \"tight_cooperation\"\n\
             [figures]\nseeds = [2, 3, 4]\n",
        ),
    ];
    for (name, text) in files {
        std::fs::write(dir.join(format!("{name}.toml")), format!("{common}{text}")).unwrap();
    }
}

#[test]
fn the_figure_study_runs_each_scenario_per_seed_and_gives_claims_with_intervals() {
    let dir = common::scratch("visuomotor-exp", "figures-seeds");
    let scenarios = dir.join("scenarios");
    std::fs::create_dir_all(&scenarios).unwrap();
    write_scenarios(&scenarios);
    let out = dir.join("out");
    let _ = std::fs::remove_dir_all(&out);
    let opts = FigureOptions {
        out: out.clone(),
        scenarios: scenarios.clone(),
        rig: None,
        trials: None,
        reuse: false,
    };
    let stop = AtomicBool::new(false);
    let claims = figures(&opts, &stop, &mut |_| {}).unwrap();
    // Run 1 in runs/, runs 2 and 3 in seeds/<k>/runs/, each scenario with its k-th seed.
    for (root, fig7_seed, fig8_seed) in [
        (out.clone(), 1, 2),
        (out.join("seeds/2"), 2, 3),
        (out.join("seeds/3"), 3, 4),
    ] {
        let s = visuomotor::report::read_summary(&root.join("runs/fig7-neural-gas")).unwrap();
        assert_eq!(s.seed, fig7_seed);
        let s = visuomotor::report::read_summary(&root.join("runs/fig8-collective")).unwrap();
        assert_eq!(s.seed, fig8_seed);
        assert!(root.join("runs/fig7-neural-gas/eval.csv").exists());
        assert!(root.join("runs/fig9-units/units=10/trials.csv").exists());
    }
    // Run 1 is what `visuomotor run` makes of the scenario.
    let single = dir.join("single");
    let _ = std::fs::remove_dir_all(&single);
    let o = bin()
        .arg("run")
        .arg(scenarios.join("fig7-neural-gas.toml"))
        .arg("--out")
        .arg(&single)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["trials.csv", "eval.csv", "oracle/trials.csv"] {
        assert!(
            std::fs::read(single.join(f)).unwrap()
                == std::fs::read(out.join("runs/fig7-neural-gas").join(f)).unwrap(),
            "{f}"
        );
    }
    // Every claim over the 3 runs, with an interval; the held-out claim is there.
    assert_eq!(
        claims.seeds,
        ["run 1".to_string(), "run 2".into(), "run 3".into()]
    );
    for (claim, _, measured) in &claims.rows {
        assert!(measured.contains("over 3 seeds"), "{claim}: {measured}");
    }
    let held = claims
        .rows
        .iter()
        .find(|r| {
            r.0.starts_with("Neural gas, held-out error after 1 and 3 fine moves at step 40")
        })
        .unwrap_or_else(|| panic!("{:#?}", claims.rows));
    assert!(
        held.2.contains("1 fine ") && held.2.contains(" ["),
        "{}",
        held.2
    );
    // The per-seed values: the first claim's error measure equals each run's own claim.
    let first = &claims.per_seed[0];
    assert_eq!(first.values.len(), 3);
    for (k, root) in [out.clone(), out.join("seeds/2"), out.join("seeds/3")]
        .iter()
        .enumerate()
    {
        let one = visuomotor::report::claims(&visuomotor::report::Runs::new(root)).unwrap();
        let v = first.values[k].unwrap();
        assert!(
            one.rows[0].2.starts_with(&format!("{v:.2} mm")),
            "{} / {v}",
            one.rows[0].2
        );
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Per-seed values"), "{md}");
    assert!(
        md.contains("| claim | measure | run 1 | run 2 | run 3 | mean [95% interval] |"),
        "{md}"
    );
    assert!(md.contains("held-out error"), "{md}");
    assert!(out.join("fig7-neural-gas.png").exists());
    // `figures --reuse` draws the same report from the runs there.
    let before = md.clone();
    let o = bin()
        .arg("figures")
        .arg("--out")
        .arg(&out)
        .arg("--scenarios")
        .arg(&scenarios)
        .arg("--reuse")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read_to_string(out.join("report.md")).unwrap(),
        before
    );
    let printed = String::from_utf8_lossy(&o.stdout);
    assert!(printed.contains("over 3 seeds"), "{printed}");
    // Lists of different lengths are refused, naming both files.
    std::fs::write(
        scenarios.join("fig8-collective.toml"),
        "trials = 80\nrig = \"kinematic\"\nseed = 2\n[figures]\nseeds = [2, 3]\n",
    )
    .unwrap();
    let e = figures(&opts, &stop, &mut |_| {}).unwrap_err().to_string();
    assert!(
        e.contains("fig7-neural-gas.toml has [1, 2, 3]")
            && e.contains("fig8-collective.toml has [2, 3]"),
        "{e}"
    );
}
