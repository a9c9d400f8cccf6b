//! Presentation output: MP4 through ffmpeg (checked with ffprobe), native GIF, and the
//! paper's figures from `plot`.

use std::path::{Path, PathBuf};

use formation_sim::render::style::ROBOT_HEX;

use crate::common::{have_program, run, stderr, temp_dir, toml_with};
use crate::render::renderer;

/// delta_obstacle cut to 2 s, written into `dir`.
fn short_scenario(dir: &Path) -> PathBuf {
    let path = dir.join("short.toml");
    std::fs::write(
        &path,
        toml_with("delta_obstacle", &[("sim", "duration", 2.0.into())]),
    )
    .unwrap();
    path
}

fn ffprobe(path: &Path) -> serde_json::Value {
    let out = std::process::Command::new("ffprobe")
        .args(["-v", "error", "-select_streams", "v:0", "-count_frames"])
        .args([
            "-show_entries",
            "stream=codec_name,width,height,nb_read_frames,pix_fmt:format=duration",
        ])
        .args(["-of", "json"])
        .arg(path)
        .output()
        .expect("ffprobe runs (install ffmpeg: apt-get install -y ffmpeg)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn mp4_has_every_frame_at_the_requested_size() {
    let install = "apt-get install -y ffmpeg";
    if !have_program("ffmpeg", install) || !have_program("ffprobe", install) {
        return;
    }
    if renderer(16, 16).is_none() {
        return;
    }
    let dir = temp_dir("video-mp4");
    let scn = short_scenario(&dir);
    let mp4 = dir.join("clip.mp4");
    let o = run(&[
        "render",
        scn.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
        "--width",
        "320",
        "--height",
        "180",
        "--fps",
        "10",
        "--video",
        mp4.to_str().unwrap(),
        "--no-frames",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!dir.join("out/frames").exists(), "--no-frames wrote frames");
    let p = ffprobe(&mp4);
    let s = &p["streams"][0];
    assert_eq!(s["codec_name"], "h264");
    assert_eq!(s["pix_fmt"], "yuv420p");
    assert_eq!(
        (s["width"].as_u64(), s["height"].as_u64()),
        (Some(320), Some(180))
    );
    assert_eq!(s["nb_read_frames"], "21", "2 s at 10 fps, both ends");
    let d: f64 = p["format"]["duration"].as_str().unwrap().parse().unwrap();
    assert!((d - 2.1).abs() < 0.05, "duration {d}");
    // Odd sizes are padded to even ones for yuv420p.
    let odd = dir.join("odd.mp4");
    let o = run(&[
        "render",
        scn.to_str().unwrap(),
        "--out",
        dir.join("out2").to_str().unwrap(),
        "--width",
        "321",
        "--height",
        "181",
        "--fps",
        "5",
        "--video",
        odd.to_str().unwrap(),
        "--no-frames",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s = &ffprobe(&odd)["streams"][0];
    assert_eq!(
        (s["width"].as_u64(), s["height"].as_u64()),
        (Some(322), Some(182))
    );
}

#[test]
fn missing_ffmpeg_is_a_clear_runtime_error_and_writes_nothing() {
    if renderer(16, 16).is_none() {
        return;
    }
    let dir = temp_dir("video-noffmpeg");
    let scn = short_scenario(&dir);
    let mp4 = dir.join("clip.mp4");
    let empty = dir.join("empty-path");
    std::fs::create_dir_all(&empty).unwrap();
    let o = crate::common::bin()
        .args([
            "render",
            scn.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
        ])
        .args([
            "--width",
            "64",
            "--height",
            "36",
            "--video",
            mp4.to_str().unwrap(),
        ])
        .env("PATH", &empty)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("apt-get install -y ffmpeg"),
        "{}",
        stderr(&o)
    );
    assert!(!mp4.exists() && !dir.join("out").exists());
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name())
        .collect();
    assert!(
        leftovers
            .iter()
            .all(|n| !n.to_string_lossy().contains(".part")),
        "{leftovers:?}"
    );
}

#[test]
fn gif_decodes_with_the_strided_frame_count() {
    if renderer(16, 16).is_none() {
        return;
    }
    let dir = temp_dir("video-gif");
    let scn = short_scenario(&dir);
    let gif_path = dir.join("clip.gif");
    let o = run(&[
        "render",
        scn.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
        "--width",
        "320",
        "--height",
        "180",
        "--fps",
        "10",
        "--video",
        gif_path.to_str().unwrap(),
        "--gif-stride",
        "2",
        "--gif-scale",
        "0.5",
        "--no-frames",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts
        .read_info(std::fs::File::open(&gif_path).unwrap())
        .unwrap();
    assert_eq!((dec.width(), dec.height()), (160, 90));
    let mut frames = 0;
    let mut delays = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        frames += 1;
        delays.push(f.delay);
    }
    assert_eq!(frames, 11, "frames 0, 2, …, 20");
    assert!(
        delays.iter().all(|&d| d == 20),
        "2 frames at 10 fps = 20 cs: {delays:?}"
    );
}

#[test]
fn plot_writes_every_figure_with_the_robot_colours() {
    let dir = temp_dir("video-plot");
    let out = dir.join("out");
    let scn = crate::common::scenario_path("delta_obstacle");
    let o = run(&[
        "plot",
        scn.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--width",
        "800",
        "--height",
        "450",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let names = [
        "headings.png",
        "consensus_ref_x.png",
        "consensus_ref_y.png",
        "consensus_heading.png",
        "consensus_speed.png",
        "relative_x.png",
        "relative_y.png",
        "formation_error.png",
        "clearance.png",
        "trajectories.png",
    ];
    for name in names {
        let img = formation_sim::output::png_file::read_png(&out.join("plots").join(name))
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((img.width, img.height), (800, 450), "{name}");
        let mut colours: Vec<[u8; 3]> = img.data.chunks(3).map(|p| [p[0], p[1], p[2]]).collect();
        colours.sort();
        colours.dedup();
        assert!(
            colours.len() > 20,
            "{name} looks blank ({} colours)",
            colours.len()
        );
        if name != "formation_error.png" {
            for (i, &hex) in ROBOT_HEX
                .iter()
                .take(if name.starts_with("relative") { 4 } else { 5 })
                .enumerate()
            {
                let c = [(hex >> 16) as u8, (hex >> 8) as u8, hex as u8];
                assert!(
                    colours.binary_search(&c).is_ok(),
                    "{name}: robot {} colour missing",
                    i + 1
                );
            }
        }
    }
    // A second run refuses to overwrite; --force replaces the plots.
    let o = run(&[
        "plot",
        scn.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let o = run(&[
        "plot",
        scn.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--force",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn plot_on_an_invalid_scenario_exits_2_and_writes_nothing() {
    let dir = temp_dir("video-plot-bad");
    let path = dir.join("bad.toml");
    std::fs::write(
        &path,
        toml_with("delta", &[("robots", "w_max", (-2.0).into())]),
    )
    .unwrap();
    let out = dir.join("out");
    let o = run(&[
        "plot",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("robots.w_max: must be positive (got -2)"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
}

/// Issue 11: an `ffmpeg` that fails at once, is killed mid-stream, writes garbage and
/// exits 0, or never reads its input: each is exit 1 with a message saying what
/// happened, and no file under the final name.
#[test]
fn broken_encoders_fail_cleanly_and_leave_no_video() {
    if renderer(16, 16).is_none() {
        return;
    }
    let dir = temp_dir("video-fake-encoders");
    let scn = short_scenario(&dir);
    let fakes = [
        ("exit1", "#!/bin/sh\necho 'fake failure' >&2\nexit 1\n", "exit status 1"),
        ("killed", "#!/bin/sh\nhead -c 100000 > /dev/null\nkill -9 $$\n", "killed by signal 9"),
        (
            "garbage",
            "#!/bin/sh\ncat > /dev/null\nfor a; do last=$a; done\nhead -c 5000 /dev/urandom > \"$last\"\nexit 0\n",
            "reported 0 of",
        ),
        ("stuck", "#!/bin/sh\nexec sleep 600\n", "took no input for 2 s"),
    ];
    for (name, script, says) in fakes {
        let bin_dir = dir.join(name);
        std::fs::create_dir_all(&bin_dir).unwrap();
        let ffmpeg = bin_dir.join("ffmpeg");
        std::fs::write(&ffmpeg, script).unwrap();
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&ffmpeg, std::fs::Permissions::from_mode(0o755)).unwrap();
        }
        let path = format!(
            "{}:{}",
            bin_dir.display(),
            std::env::var("PATH").unwrap_or_default()
        );
        let mp4 = dir.join(format!("{name}.mp4"));
        let o = crate::common::bin()
            .args(["render", scn.to_str().unwrap(), "--no-frames"])
            .args(["--out", dir.join(format!("out-{name}")).to_str().unwrap()])
            .args([
                "--width",
                "64",
                "--height",
                "36",
                "--video",
                mp4.to_str().unwrap(),
            ])
            .env("PATH", path)
            .env("FORMATION_SIM_ENCODER_TIMEOUT", "2")
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{name}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("{name}.mp4 was not written")),
            "{name}: {}",
            stderr(&o)
        );
        assert!(!mp4.exists(), "{name}: a video under the final name");
        let parts = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".part"))
            .count();
        assert_eq!(parts, 0, "{name}: temporary files left");
    }
}
