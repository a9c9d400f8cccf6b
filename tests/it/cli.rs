//! The `simulate` output contracts of README.md ("Output files"): files, JSON fields, CSV header, 1-based
//! robots, and the refusal to overwrite without --force.

use crate::common::{run, scenario_path, stderr, temp_dir};

#[test]
fn simulate_writes_the_summary_and_telemetry_contracts() {
    let dir = temp_dir("cli-simulate");
    let out = dir.join("out");
    let scn = scenario_path("delta_obstacle");
    let o = run(&[
        "simulate",
        scn.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "scenario",
        "robots",
        "steps",
        "duration",
        "digest",
        "consensus",
        "final",
        "formation_converged_at",
        "graph",
        "obstacles",
        "robots_min_distance",
        "robot_collisions",
        "pairs",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(summary["robots"], 5);
    assert_eq!(summary["steps"], 5000);
    assert_eq!(summary["digest"].as_str().unwrap().len(), 16);
    for key in ["heading", "speed", "ref_x", "ref_y"] {
        assert!(summary["consensus"]["spread"][key].is_number());
    }
    for key in [
        "formation_error",
        "max_abs_heading",
        "mean_abs_heading_last_5s",
    ] {
        assert!(summary["final"][key].is_number(), "final.{key}");
    }
    assert_eq!(
        summary["final"]["mean_speed_last_5s"]
            .as_array()
            .unwrap()
            .len(),
        5
    );
    for key in [
        "connected_throughout",
        "first_disconnected_at",
        "max_components",
    ] {
        assert!(summary["graph"].get(key).is_some(), "graph.{key}");
    }
    for key in ["min_clearance", "collisions", "avoid_episodes"] {
        assert!(summary["obstacles"].get(key).is_some(), "obstacles.{key}");
    }
    assert_eq!(summary["pairs"][0]["i"], 1);
    assert_eq!(summary["pairs"][0]["j"], 2);

    let csv = std::fs::read_to_string(out.join("telemetry.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,robot,x,y,theta,v,w,mode,theta_c,v_c,ref_x,ref_y,target_x,target_y,clearance,phi,phi_o,delta_phi,avoid_x,avoid_y,contact,crashed,separating"
    );
    // 30 fps over 50 s: 1501 samples × 5 robots; robots numbered 1..5.
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 1501 * 5);
    let robots: Vec<&str> = rows[..5]
        .iter()
        .map(|r| r.split(',').nth(1).unwrap())
        .collect();
    assert_eq!(robots, ["1", "2", "3", "4", "5"]);
    assert!(rows.iter().any(|r| r.contains(",AVOID,")));
    // The last sample is t = 50 and agrees with the summary's consensus speed.
    let last: Vec<&str> = rows[rows.len() - 5].split(',').collect();
    assert_eq!(last[0], "50");
    let vc: f64 = last[9].parse().unwrap();
    assert_eq!(vc, summary["consensus"]["speed"].as_f64().unwrap());

    // A second run refuses to overwrite; --force does.
    let o = run(&[
        "simulate",
        scn.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    let o = run(&[
        "simulate",
        scn.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--force",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let again: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        again["digest"], summary["digest"],
        "same scenario ⇒ same digest"
    );
    // No temporary files left behind.
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".part")), "{names:?}");
}

#[test]
fn a_split_group_is_reported_as_disconnected() {
    // Seed 3 of the line scenario: the group splits at t = 0.4 s and rejoins later.
    let dir = temp_dir("cli-split");
    let path = dir.join("split.toml");
    std::fs::write(
        &path,
        crate::common::toml_with("line", &[("sim", "seed", 3.into())]),
    )
    .unwrap();
    let out = dir.join("out");
    let o = run(&[
        "simulate",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("communication graph split"),
        "{}",
        stderr(&o)
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["graph"]["connected_throughout"], false);
    assert!(s["graph"]["first_disconnected_at"].as_f64().unwrap() > 0.0);
    assert!(s["graph"]["max_components"].as_u64().unwrap() >= 2);
}

#[test]
fn usage_errors_exit_2() {
    let o = run(&["simulate"]);
    assert_eq!(o.status.code(), Some(2));
    let o = run(&["frobnicate"]);
    assert_eq!(o.status.code(), Some(2));
    let o = run(&["--help"]);
    assert_eq!(o.status.code(), Some(0));
}

/// `--telemetry-format parquet`: the same rows and columns as the CSV, typed, and the
/// same values to the bit; the summary does not change.
#[test]
fn parquet_telemetry_holds_the_csv_rows_typed() {
    use parquet::basic::{LogicalType, Type};
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let dir = temp_dir("cli-parquet");
    let scn = scenario_path("delta_obstacle");
    let (csv_dir, pq_dir) = (dir.join("csv"), dir.join("pq"));
    for (d, format) in [(&csv_dir, "csv"), (&pq_dir, "parquet")] {
        let o = run(&[
            "simulate",
            scn.to_str().unwrap(),
            "--out",
            d.to_str().unwrap(),
            "--telemetry-format",
            format,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert!(!pq_dir.join("telemetry.csv").exists());
    assert_eq!(
        std::fs::read(csv_dir.join("summary.json")).unwrap(),
        std::fs::read(pq_dir.join("summary.json")).unwrap()
    );
    let text = std::fs::read_to_string(csv_dir.join("telemetry.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();

    let f = std::fs::File::open(pq_dir.join("telemetry.parquet")).unwrap();
    let reader = SerializedFileReader::new(f).unwrap();
    // The CSV's columns, typed: `robot` an unsigned 32-bit integer, `mode` a string,
    // `clearance` a nullable double.
    let schema = reader.metadata().file_metadata().schema_descr_ptr();
    let names: Vec<&str> = schema.columns().iter().map(|c| c.name()).collect();
    assert_eq!(names, header);
    let col = |name: &str| {
        let c = schema.columns().iter().find(|c| c.name() == name).unwrap();
        (
            c.physical_type(),
            c.logical_type_ref().cloned(),
            c.self_type().is_optional(),
        )
    };
    let unsigned32 = LogicalType::Integer {
        bit_width: 32,
        is_signed: false,
    };
    assert_eq!(col("robot"), (Type::INT32, Some(unsigned32), false));
    assert_eq!(col("x"), (Type::DOUBLE, None, false));
    assert_eq!(
        col("mode"),
        (Type::BYTE_ARRAY, Some(LogicalType::String), false)
    );
    assert_eq!(col("clearance"), (Type::DOUBLE, None, true));
    let mut n = 0;
    for row in reader {
        let row = row.unwrap();
        let cells: Vec<&Field> = row.get_column_iter().map(|(_, v)| v).collect();
        let r = &rows[n];
        assert_eq!(cells[1], &Field::UInt(r[1].parse().unwrap()), "row {n}");
        assert_eq!(cells[2], &Field::Double(r[2].parse().unwrap()), "row {n}");
        assert_eq!(cells[7], &Field::Str(r[7].to_string()), "row {n}");
        match r[14] {
            "" => assert_eq!(cells[14], &Field::Null, "row {n}"),
            c => assert_eq!(cells[14], &Field::Double(c.parse().unwrap()), "row {n}"),
        }
        n += 1;
    }
    assert_eq!(n, rows.len());
    // Smaller than the CSV.
    let (a, b) = (
        std::fs::metadata(csv_dir.join("telemetry.csv"))
            .unwrap()
            .len(),
        std::fs::metadata(pq_dir.join("telemetry.parquet"))
            .unwrap()
            .len(),
    );
    assert!(b * 3 < a, "parquet {b} bytes, csv {a}");
}

/// A flag that sets a scenario key is held to the key's rules, and the message names
/// both the key and the flag; a bad environment variable is named too. Exit 2, nothing
/// written.
#[test]
fn flag_and_environment_problems_name_what_was_typed() {
    let dir = temp_dir("cli-flags");
    let out = dir.join("out");
    let scn = scenario_path("delta");
    let (scn, out) = (scn.to_str().unwrap(), out.to_str().unwrap());
    let o = run(&[
        "simulate",
        scn,
        "--out",
        out,
        "--telemetry-format",
        "csv",
        "--telemetry-every",
        "2000000000",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("telemetry.every (--telemetry-every 2000000000):"),
        "{}",
        stderr(&o)
    );
    let o = crate::common::bin()
        .args(["check", scn])
        .env("FORMATION_SIM_LANES", "3")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("FORMATION_SIM_LANES=\"3\": must be 1 or 2"),
        "{}",
        stderr(&o)
    );
    assert!(!std::path::Path::new(out).exists(), "nothing is written");
}
