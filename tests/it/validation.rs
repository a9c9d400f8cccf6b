//! Bad scenarios: each problem is reported with its key path and value, all at once,
//! with exit code 2, and nothing is written.

use crate::common::{run, stderr, temp_dir, toml_with};

/// Writes `text` as a scenario file and runs `check` on it.
fn check_text(name: &str, text: &str) -> (i32, String) {
    let dir = temp_dir(&format!("validation-{name}"));
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let out = run(&["check", path.to_str().unwrap()]);
    (out.status.code().unwrap_or(-1), stderr(&out))
}

fn expect_problem(name: &str, edits: &[(&str, &str, toml::Value)], needle: &str) {
    let text = toml_with("delta_obstacle", edits);
    let (code, err) = check_text(name, &text);
    assert_eq!(code, 2, "{name}: exit code (stderr: {err})");
    assert!(
        err.contains(needle),
        "{name}: expected {needle:?} in:\n{err}"
    );
}

#[test]
fn bad_obstacle_shapes_name_their_key_path_and_exit_2() {
    let base = "[formation]\nshape = \"line\"\ncount = 2\nspacing = 0.5\n\
                [initial]\nmode = \"explicit\"\nposes = [[0.0, 0.0, 0.0, 1.0], [0.0, 0.5, 0.0, 1.0]]\n";
    let cases: [(&str, &str); 10] = [
        (
            "polygon = [[5, 0], [6, 0]]",
            "obstacles.0.polygon: needs at least 3 distinct vertices (got 2)",
        ),
        (
            "polygon = [[5, 0], [6, 0], [6, 0], [5, 1]]",
            "obstacles.0.polygon.2: repeats the vertex before it (6, 0)",
        ),
        (
            "polygon = [[5, 0], [7, 2], [7, 0], [5, 2]]",
            "obstacles.0.polygon.0: the edge from vertex 0 to 1 meets the edge from vertex 2 to 3",
        ),
        (
            "polygon = [[5, 0], [7, 0], [6, 0]]",
            "obstacles.0.polygon.1: the polygon doubles back on itself here",
        ),
        (
            "polygon = [[5, 0], [7, 0, 1], [6, 1]]",
            "obstacles.0.polygon.1: must be a pair [x, y] (got 3 numbers)",
        ),
        (
            "polygon = [[5, 0], [7, nan], [6, 1]]",
            "obstacles.0.polygon.1: must be finite numbers",
        ),
        (
            "wall = [[5, -1], [5, 1]]",
            "obstacles.0.thickness: is required for a wall (m)",
        ),
        (
            "wall = [[5, -1], [5, 1]]\nthickness = -0.2",
            "obstacles.0.thickness: must be positive (got -0.2)",
        ),
        (
            "wall = [[5, -1], [5, 1]]\npolygon = [[5, 0], [6, 0], [6, 1]]\nthickness = 0.2",
            "obstacles.0: takes one shape: a disc (center and radius), a polygon, or a wall (got polygon and wall)",
        ),
        (
            "polygon = [[-1, -1], [1, -1], [1, 1], [-1, 1]]",
            "initial.poses[0]: robot 1 at (0, 0) starts inside obstacles.0 (polygon of 4 vertices)",
        ),
    ];
    for (k, (obstacle, needle)) in cases.iter().enumerate() {
        let text = format!("{base}[[obstacles]]\n{obstacle}\n");
        let (code, err) = check_text(&format!("shape{k}"), &text);
        assert_eq!(code, 2, "{obstacle}: exit code (stderr: {err})");
        assert!(
            err.contains(needle),
            "{obstacle}: expected {needle:?} in:\n{err}"
        );
    }
    // A robot just outside a wall but within its body radius of it is refused too.
    let text = format!("{base}[[obstacles]]\nwall = [[0.15, -1], [0.15, 1]]\nthickness = 0.2\n");
    let (code, err) = check_text("shape-wall-body", &text);
    assert_eq!(code, 2);
    assert!(
        err.contains("starts inside obstacles.0 (wall of 2 vertices, thickness 0.2)"),
        "{err}"
    );
    // And nothing is written by simulate for such a file.
    let dir = temp_dir("validation-shape-nothing");
    let path = dir.join("bad.toml");
    std::fs::write(
        &path,
        format!("{base}[[obstacles]]\npolygon = [[5, 0], [6, 0]]\n"),
    )
    .unwrap();
    let out_dir = dir.join("out");
    let out = run(&[
        "simulate",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(!out_dir.exists(), "a refused scenario wrote {out_dir:?}");
}

#[test]
fn each_bad_key_names_itself_and_exits_2() {
    expect_problem(
        "speed_range",
        &[(
            "initial",
            "speed_range",
            toml::Value::Array(vec![1.0.into(), 0.5.into()]),
        )],
        "initial.speed_range: must be [low, high] in m/s, 0 ≤ low ≤ high ≤ 1000 (got [1.0, 0.5])",
    );
    expect_problem(
        "vmin",
        &[("robots", "v_min", 1.7.into())],
        "robots.v_min: must be below robots.v_max (got 1.7 ≥ 1.5)",
    );
    expect_problem(
        "dt",
        &[("sim", "dt", (-0.01).into())],
        "sim.dt: must be positive (got -0.01)",
    );
    expect_problem(
        "duration",
        &[("sim", "duration", 0.0.into())],
        "sim.duration: must be positive (got 0)",
    );
    expect_problem(
        "comm_period",
        &[("sim", "comm_period", 0.015.into())],
        "sim.comm_period: must be a whole number",
    );
    expect_problem(
        "clearance",
        &[("avoidance", "clearance", 0.9.into())],
        "avoidance.clearance: must be at most sensor.range − v_max / w_max = 0.75 m",
    );
    expect_problem(
        "law",
        &[("avoidance", "law", "slidng".into())],
        "avoidance.law: must be \"sliding\" or \"angle\" (got \"slidng\")",
    );
    expect_problem(
        "method",
        &[("formation", "method", "flocking".into())],
        "formation.method: must be \"savkin\", \"leader_follower\" or \"displacement\" (got \"flocking\")",
    );
    expect_problem(
        "leader",
        &[
            ("formation", "method", "leader_follower".into()),
            ("formation", "leader", 9.into()),
        ],
        "formation.leader: must be a robot, 1 to 5 (got 9)",
    );
    expect_problem(
        "leader_only",
        &[("formation", "leader", 2.into())],
        "formation.leader: only applies to method = \"leader_follower\"",
    );
    expect_problem(
        "fail_at",
        &[("faults", "fail_robot", 2.into())],
        "faults.fail_at: is required with faults.fail_robot",
    );
    expect_problem(
        "fail_time",
        &[
            ("faults", "fail_robot", 2.into()),
            ("faults", "fail_at", 99.0.into()),
        ],
        "faults.fail_at: must be a time from 0 to sim.duration = 50 s (got 99)",
    );
    expect_problem(
        "noise",
        &[("faults", "heading_noise", (-0.1).into())],
        "faults.heading_noise: must be a standard deviation of 0 or more (got -0.1)",
    );
    expect_problem(
        "loss",
        &[("faults", "message_loss", 1.5.into())],
        "faults.message_loss: must be a probability from 0 to 1 (got 1.5)",
    );
    expect_problem(
        "physics",
        &[("physics", "robots", "bounce".into())],
        "physics.robots: must be \"stop\", \"slide\" or \"pass\" (got \"bounce\")",
    );
    expect_problem(
        "separation_range",
        &[("separation", "range", 0.15.into())],
        "separation.range: must exceed 2 × robots.body_radius = 0.2 m, or robots touch before they react (got 0.15)",
    );
    expect_problem(
        "separation_close",
        &[("separation", "close", 0.6.into())],
        "separation.close: must be at most separation.range = 0.43 m (got 0.6)",
    );
    expect_problem(
        "separation_margin",
        &[("separation", "margin", (-0.1).into())],
        "separation.margin: must be a distance of 0 m or more (got -0.1)",
    );
    expect_problem(
        "overlapping_start",
        &[
            ("physics", "robots", "slide".into()),
            ("initial", "mode", "explicit".into()),
            (
                "initial",
                "poses",
                toml::Value::Array(
                    [[0.0, 0.0], [0.1, 0.0], [1.0, 0.0], [1.5, 0.0], [2.0, 0.0]]
                        .iter()
                        .map(|&[x, y]| {
                            toml::Value::Array(vec![x.into(), y.into(), 0.0.into(), 1.0.into()])
                        })
                        .collect(),
                ),
            ),
        ],
        "initial.poses[1]: robot 2's body overlaps robot 1's",
    );
    expect_problem(
        "radius",
        &[("obstacles", "radius", (-1.0).into())],
        "obstacles.0.radius: must be positive (got -1)",
    );
    expect_problem(
        "range",
        &[("robots", "comm_range", f64::NAN.into())],
        "robots.comm_range: must be a finite number (got NaN)",
    );
    expect_problem(
        "width",
        &[("render", "width", 20000.into())],
        "render.width: must be between 1 and 16384 pixels (got 20000)",
    );
    expect_problem(
        "sensor_fill",
        &[("render", "sensor_fill", "sometimes".into())],
        "render.sensor_fill: must be \"sensing\" or \"always\" (got \"sometimes\")",
    );
    expect_problem(
        "count",
        &[("formation", "count", 20_000_000.into())],
        "formation.count: must be between 1 and 10000000 (got 20000000)",
    );
    expect_problem(
        "layer",
        &[(
            "render",
            "layers",
            toml::Value::Array(vec!["grid".into(), "robtos".into()]),
        )],
        "render.layers[1]: unknown layer \"robtos\"",
    );
    expect_problem(
        "shape",
        &[("formation", "shape", "star".into())],
        "formation.shape: must be \"line\", \"delta\", \"wedge\", \"grid\" or \"circle\" (got \"star\")",
    );
}

#[test]
fn every_problem_is_reported_at_once() {
    let text = toml_with(
        "delta_obstacle",
        &[
            ("robots", "v_min", 1.7.into()),
            ("sim", "dt", 0.0.into()),
            ("avoidance", "gain", (-1.0).into()),
        ],
    );
    let (code, err) = check_text("many", &text);
    assert_eq!(code, 2);
    assert!(err.contains("3 problems"), "{err}");
    for key in ["robots.v_min", "sim.dt", "avoidance.gain"] {
        assert!(err.contains(key), "{key} missing from:\n{err}");
    }
}

#[test]
fn explicit_poses_are_checked() {
    let text = r#"
        [formation]
        offsets = [[0.0, 0.0], [0.0, 0.5]]
        [initial]
        mode = "explicit"
        poses = [[0.0, 0.0, 0.0, 1.0], [5.0, 0.0, 0.0, 3.0]]
        [[obstacles]]
        center = [5.0, 0.0]
        radius = 1.0
    "#;
    let (code, err) = check_text("poses", text);
    assert_eq!(code, 2);
    assert!(
        err.contains("initial.poses[1]: speed must be within"),
        "{err}"
    );
    assert!(
        err.contains("initial.poses[1]: robot 2 at (5, 0) starts inside obstacles.0"),
        "{err}"
    );
    let text = "[formation]\noffsets = [[0.0, 0.0]]\n[initial]\nposes = [[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]]\n";
    let (code, err) = check_text("poses_count", text);
    assert_eq!(code, 2);
    assert!(
        err.contains("initial.poses: lists 2 robots but the formation has 1 offsets"),
        "{err}"
    );
}

#[test]
fn syntax_errors_and_unknown_keys_keep_line_and_column() {
    let (code, err) = check_text("syntax", "[sim]\nduration = = 5\n");
    assert_eq!(code, 2);
    assert!(err.contains("line 2, column"), "{err}");
    let (code, err) = check_text(
        "unknown",
        "[sim]\nduraton = 5.0\n[formation]\nshape = \"line\"\n",
    );
    assert_eq!(code, 2);
    assert!(
        err.contains("sim.duraton (line 2, column 1): unknown key `duraton`"),
        "{err}"
    );
}

/// Issue 11, case 6: type errors, unknown keys and bad values all at once, each with
/// its full key path (and line and column for the TOML-level ones).
#[test]
fn every_problem_of_a_file_is_reported_at_once() {
    let (code, err) = check_text(
        "all-at-once",
        "bogus = 1\n[sim]\ndt = \"slow\"\nduration = -5.0\n[robots]\nv_max = \"fast\"\n[formation]\nshape = \"line\"\n",
    );
    assert_eq!(code, 2, "{err}");
    for needle in [
        "4 problems",
        "bogus (line 1, column 1): unknown key `bogus`",
        "sim.dt (line 3, column 6): must be a number (got a string)",
        "robots.v_max (line 6, column 9): must be a number (got a string)",
        "sim.duration: must be positive (got -5)",
    ] {
        assert!(err.contains(needle), "{needle:?} missing in:\n{err}");
    }
}

#[test]
fn missing_formation_and_missing_file() {
    let (code, err) = check_text("noformation", "[sim]\nduration = 5.0\n");
    assert_eq!(code, 2);
    assert!(err.contains("formation: is required"), "{err}");
    let out = run(&["check", "no/such/file.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("no/such/file.toml: cannot read the scenario"));
}

#[test]
fn an_invalid_scenario_writes_nothing() {
    let dir = temp_dir("validation-nothing");
    let path = dir.join("bad.toml");
    std::fs::write(
        &path,
        toml_with("delta", &[("robots", "v_min", 2.0.into())]),
    )
    .unwrap();
    let out_dir = dir.join("out");
    let out = run(&[
        "simulate",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        !out_dir.exists(),
        "an output directory was created for a bad scenario"
    );
}

#[test]
fn angle_law_on_a_small_disc_is_a_warning_not_an_error() {
    let text = toml_with("delta_obstacle", &[("avoidance", "law", "angle".into())]);
    let dir = temp_dir("validation-warn");
    let path = dir.join("warn.toml");
    std::fs::write(&path, text).unwrap();
    let out = run(&["check", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("warning:") && stdout.contains("r_s² / (2 d_o) = 2.250 m"),
        "{stdout}"
    );
}

/// `[telemetry] every` chooses the rate (and so accepts a large file); a bad value is a
/// problem with its key.
#[test]
fn telemetry_every_in_the_scenario() {
    let (code, err) = check_text(
        "telemetry-bad",
        "[formation]\nshape = \"line\"\n[telemetry]\nevery = -1\n",
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("telemetry.every: must be a whole number"),
        "{err}"
    );
    let (code, err) = check_text(
        "telemetry-format",
        "[formation]\nshape = \"line\"\n[telemetry]\nformat = \"xlsx\"\n",
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("telemetry.format: must be \"csv\" or \"parquet\" (got \"xlsx\")"),
        "{err}"
    );
    let dir = temp_dir("telemetry-every");
    let path = dir.join("t.toml");
    std::fs::write(
        &path,
        "[sim]\nduration = 1.0\n[formation]\nshape = \"line\"\n[telemetry]\nevery = 10\n",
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
    let csv = std::fs::read_to_string(out.join("telemetry.csv")).unwrap();
    // 31 frames at 30 fps, every 10th: frames 0, 10, 20, 30 of 5 robots, plus the header.
    assert_eq!(csv.lines().count(), 1 + 4 * 5, "{csv}");
}

/// Two bad items in one list, and a list that would come out one short: every problem
/// keeps its key path, and no false problem follows from the dropped keys.
#[test]
fn bad_list_items_keep_their_paths_and_add_no_false_problem() {
    let (code, err) = check_text(
        "bad-items",
        "[robots]\nv_min = 5.0\n[formation]\noffsets = [[0, 0], [0.5, \"x\"], [1, \"y\"], [1, 1]]\n[initial]\nmode = \"explicit\"\nposes = [[0, 0, 0, 1], [0, 1, 0, 1], [0, 2, 0, 1], [0, 3, 0, 1]]\n",
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("formation.offsets.1.1 (line 4"), "{err}");
    assert!(err.contains("formation.offsets.2.1 (line 4"), "{err}");
    assert!(
        err.contains("robots.v_min: must be below robots.v_max"),
        "{err}"
    );
    assert!(!err.contains("invalid type"), "{err}");
    assert!(!err.contains("initial.poses: lists"), "{err}");
}

#[test]
fn a_duplicate_key_is_named_with_its_table() {
    let text = "[sim]\nseed = 3\nduration = 5.0\nseed = 4\n\
                [formation]\nshape = \"line\"\ncount = 2\nspacing = 0.5\n";
    let (code, err) = check_text("duplicate", text);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("line 4, column 1: duplicate key `seed` in [sim]"),
        "{err}"
    );
}
