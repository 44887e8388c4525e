//! `furuta animate` in a real browser: headless Chromium loads the page from a
//! file:// address, the pose the page drew at a chosen time is checked against
//! the CSV's angles, and a screenshot is decoded and checked for the rig.
//!
//! Chromium is Debian's `chromium` package (`.ci/run` installs it). Without it
//! this test fails and says how to install it, unless `FURUTA_SKIP_BROWSER=1`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Table I geometry: arm length L0 [m] and pendulum length 2·l1 [m].
const L0: f64 = 0.1414;
const PENDULUM: f64 = 0.295;
/// Positions are compared to 1e-5 m and angles to 1e-5 rad: the page embeds
/// angles rounded to 1e-6 rad, and draws in f64.
const TOL: f64 = 1e-5;

fn furuta(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_furuta")).args(args).output().expect("run furuta");
    assert!(out.status.success(), "furuta {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    out
}

/// The Chromium binary, or `None` when the test is told to skip without it.
fn chromium() -> Option<PathBuf> {
    let found = std::env::var_os("PATH")
        .into_iter()
        .flat_map(|p| std::env::split_paths(&p).collect::<Vec<_>>())
        .flat_map(|d| ["chromium", "chromium-browser"].map(|n| d.join(n)))
        .find(|p| p.is_file());
    if found.is_none() && std::env::var("FURUTA_SKIP_BROWSER").as_deref() == Ok("1") {
        eprintln!("FURUTA_SKIP_BROWSER=1: skipping the browser test (no chromium on PATH)");
        return None;
    }
    Some(found.expect(
        "chromium is not installed: run `apt-get update && apt-get install -y chromium` \
         (Debian's package; .ci/run does this), or set FURUTA_SKIP_BROWSER=1 to skip this test",
    ))
}

/// Runs headless Chromium on `url` with `extra` arguments, killing it after 90 s;
/// returns its standard output. The output goes through files, not pipes: a
/// dumped DOM is larger than a pipe's buffer, and nobody reads the pipe while we wait.
fn headless(chromium: &Path, profile: &Path, extra: &[String], url: &str) -> String {
    let out_path = profile.join("stdout.txt");
    let err_path = profile.join("stderr.txt");
    let mut child = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
        ])
        .arg(format!("--user-data-dir={}", profile.join("profile").display()))
        .args(extra)
        .arg(url)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out_path).expect("stdout file"))
        .stderr(std::fs::File::create(&err_path).expect("stderr file"))
        .spawn()
        .expect("start chromium");
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for chromium") {
            break status;
        }
        if start.elapsed() > Duration::from_secs(90) {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "chromium did not finish within 90 s on {url}: {}",
                std::fs::read_to_string(&err_path).unwrap_or_default()
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(status.success(), "chromium failed on {url}: {}", std::fs::read_to_string(&err_path).unwrap_or_default());
    std::fs::read_to_string(&out_path).expect("chromium's output is UTF-8")
}

fn file_url(path: &Path, query: &str) -> String {
    format!("file://{}?{query}", path.canonicalize().expect("absolute path").display())
}

/// Rows (t, θ0, θ1) of a CSV that `furuta simulate` wrote.
fn angles(csv: &Path) -> Vec<[f64; 3]> {
    let text = std::fs::read_to_string(csv).expect("read csv");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,tau,theta0,omega0,theta1,omega1"));
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().expect("number")).collect();
            [v[0], v[2], v[4]]
        })
        .collect()
}

/// The drawn poses that the page wrote into `#furuta-pose` for `?t=…`.
fn drawn_poses(dom: &str) -> Vec<serde_json::Value> {
    let start =
        dom.find(r#"<pre id="furuta-pose">"#).expect("the page has #furuta-pose") + r#"<pre id="furuta-pose">"#.len();
    let end = start + dom[start..].find("</pre>").expect("end of #furuta-pose");
    let json = &dom[start..end];
    assert!(!json.is_empty(), "the page's script did not write the drawn pose: did it run?");
    serde_json::from_str(json).unwrap_or_else(|e| panic!("#furuta-pose is not JSON ({e}): {json}"))
}

fn vector(v: &serde_json::Value, key: &str) -> [f64; 3] {
    let a = v[key].as_array().unwrap_or_else(|| panic!("{key} is not an array: {v}"));
    assert_eq!(a.len(), 3, "{key}");
    [0, 1, 2].map(|i| a[i].as_f64().expect("number"))
}

/// Checks a drawn pose against the angles (θ0, θ1) it must show: the arm tip at
/// L0 (cos θ0, sin θ0) from the motor axis, the pendulum 2·l1 long from the arm
/// tip, perpendicular to the arm, θ1 from the upward vertical.
fn assert_pose(pose: &serde_json::Value, theta0: f64, theta1: f64, what: &str) {
    let th0 = pose["theta0"].as_f64().expect("theta0");
    let th1 = pose["theta1"].as_f64().expect("theta1");
    assert!(
        (th0 - theta0).abs() < TOL && (th1 - theta1).abs() < TOL,
        "{what}: drew θ0 = {th0}, θ1 = {th1}; CSV {theta0}, {theta1}"
    );
    let o = vector(pose, "origin");
    let arm = vector(pose, "arm_tip");
    let tip = vector(pose, "pendulum_tip");
    let axis_top = vector(pose, "axis_top");
    let expect_arm = [o[0] + L0 * theta0.cos(), o[1] + L0 * theta0.sin()];
    assert!(
        (arm[0] - expect_arm[0]).abs() < TOL && (arm[1] - expect_arm[1]).abs() < TOL,
        "{what}: arm tip {arm:?}, expected {expect_arm:?}"
    );
    assert!((arm[2] - axis_top[2]).abs() < 1e-12, "{what}: the arm is horizontal");
    let d = [tip[0] - arm[0], tip[1] - arm[1], tip[2] - arm[2]];
    let expect =
        [-PENDULUM * theta1.sin() * theta0.sin(), PENDULUM * theta1.sin() * theta0.cos(), PENDULUM * theta1.cos()];
    for i in 0..3 {
        assert!((d[i] - expect[i]).abs() < TOL, "{what}: pendulum {d:?}, expected {expect:?}");
    }
}

#[test]
fn headless_chromium_draws_the_csv_pose_and_a_visible_rig() {
    let Some(chromium) = chromium() else { return };
    let dir = tempfile::tempdir().expect("temp dir");
    let measured = dir.path().join("measured.csv");
    let simulated = dir.path().join("simulated.csv");
    furuta(&["simulate", "-o", measured.to_str().expect("utf-8"), "--stop", "2"]);
    furuta(&["simulate", "-o", simulated.to_str().expect("utf-8"), "--stop", "2", "--amplitude", "0.15"]);
    let single = dir.path().join("single.html");
    let ghosted = dir.path().join("ghosted.html");
    furuta(&["animate", measured.to_str().expect("utf-8"), "-o", single.to_str().expect("utf-8")]);
    furuta(&[
        "animate",
        measured.to_str().expect("utf-8"),
        simulated.to_str().expect("utf-8"),
        "--ghost",
        "-o",
        ghosted.to_str().expect("utf-8"),
    ]);
    let html = std::fs::read_to_string(&single).expect("read page");
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "the page must not load anything from the network"
    );
    let profile = tempfile::tempdir().expect("profile dir");
    let rows_m = angles(&measured);
    let rows_s = angles(&simulated);

    // A sample time (t = 1.0 s is row 1000) and a time between samples (linear interpolation).
    for (query, t) in [("t=1.0", 1.0), ("t=1.2345", 1.2345)] {
        let dom = headless(&chromium, profile.path(), &["--dump-dom".into()], &file_url(&single, query));
        let poses = drawn_poses(&dom);
        assert_eq!(poses.len(), 1);
        assert!((poses[0]["t"].as_f64().expect("t") - t).abs() < 1e-12);
        let k = (t * 1000.0_f64).floor() as usize;
        let f = (t - rows_m[k][0]) / (rows_m[k + 1][0] - rows_m[k][0]);
        let at = |i: usize| rows_m[k][i] + f * (rows_m[k + 1][i] - rows_m[k][i]);
        assert_pose(&poses[0], at(1), at(2), query);
        let origin = vector(&poses[0], "origin");
        assert_eq!(origin, [0.0; 3]);
    }

    // Playing: the clock advances from t = 0 and each frame draws the CSV's pose at its time.
    // Headless Chromium does not promise animation frames within a virtual-time budget
    // (an idle page's budget can run out before the first frame), so up to three tries.
    let mut playing = Vec::new();
    for _ in 0..3 {
        let dom = headless(
            &chromium,
            profile.path(),
            &["--dump-dom".into(), "--virtual-time-budget=3000".into()],
            &file_url(&single, "play=1"),
        );
        assert!(
            dom.contains(r#"<button id="play" type="button" title="Play or pause (space)">Pause</button>"#),
            "the page is playing"
        );
        playing = drawn_poses(&dom);
        if playing[0]["t"].as_f64().expect("t") > 0.0 {
            break;
        }
    }
    let poses = playing;
    let t = poses[0]["t"].as_f64().expect("t");
    assert!(t > 0.0 && t <= 2.0, "after 3 s of virtual time, three times, the page shows t = {t}");
    let k = (t * 1000.0).floor() as usize;
    let f = (t - rows_m[k][0]) / (rows_m[k + 1][0] - rows_m[k][0]);
    let at = |i: usize| rows_m[k][i] + f * (rows_m[k + 1][i] - rows_m[k][i]);
    assert_pose(&poses[0], at(1), at(2), "playing");

    // Ghosted: both drawn on one rig, each at its own angles.
    let dom = headless(&chromium, profile.path(), &["--dump-dom".into()], &file_url(&ghosted, "t=0.5"));
    let poses = drawn_poses(&dom);
    assert_eq!(poses.len(), 2);
    assert_pose(&poses[0], rows_m[500][1], rows_m[500][2], "ghost, measured");
    assert_pose(&poses[1], rows_s[500][1], rows_s[500][2], "ghost, simulated");
    assert_eq!(vector(&poses[0], "axis_top"), vector(&poses[1], "axis_top"), "ghosted on the same rig");
    assert!((rows_m[500][2] - rows_s[500][2]).abs() > 0.05, "the two runs differ, so the check can tell them apart");

    // Side by side: two rigs apart.
    let dom = headless(&chromium, profile.path(), &["--dump-dom".into()], &file_url(&ghosted, "t=0.5&ghost=0"));
    let poses = drawn_poses(&dom);
    let (a, b) = (vector(&poses[0], "origin"), vector(&poses[1], "origin"));
    assert!((a[1] - b[1]).abs() > 2.0 * (L0 + PENDULUM), "side by side, rigs at {a:?} and {b:?}");
    assert_pose(&poses[1], rows_s[500][1], rows_s[500][2], "side by side, simulated");

    // The screenshot at t = 1.0, on a canvas of a fixed size: the dumped DOM and the
    // screenshot see different viewports, and the projected pose must match the picture.
    const SHOT: &str = "t=1.0&canvas=640x520";
    // Not blank, and the pendulum's colour where the page says it drew the pendulum.
    let png = dir.path().join("shot.png");
    headless(
        &chromium,
        profile.path(),
        &[format!("--screenshot={}", png.display()), "--window-size=1000,700".into()],
        &file_url(&single, SHOT),
    );
    let decoder = png::Decoder::new(std::fs::File::open(&png).expect("screenshot written"));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("PNG frame");
    assert!(info.width >= 640 && info.height >= 520, "screenshot {}×{}", info.width, info.height);
    let channels = info.color_type.samples();
    assert!(channels >= 3, "colour screenshot");
    let pixel = |x: u32, y: u32| -> [i32; 3] {
        let i = ((y * info.width + x) as usize) * channels;
        [buf[i] as i32, buf[i + 1] as i32, buf[i + 2] as i32]
    };
    let near = |p: [i32; 3], c: [i32; 3], d: i32| (0..3).all(|i| (p[i] - c[i]).abs() <= d);
    let background = [0xf5, 0xf5, 0xf0];
    let (mut differing, mut pendulum, mut arm) = (0usize, 0usize, 0usize);
    let mut distinct = std::collections::HashSet::new();
    // Only the canvas (top left, 640×520): the control panel beside it is never blank.
    let (cw, ch) = (640, 520);
    for y in 0..ch {
        for x in 0..cw {
            let p = pixel(x, y);
            differing += usize::from(!near(p, background, 6));
            pendulum += usize::from(near(p, [213, 94, 0], 12));
            arm += usize::from(near(p, [0, 114, 178], 12));
            distinct.insert(p);
        }
    }
    let total = (cw * ch) as usize;
    assert!(
        differing * 100 > total * 3,
        "screenshot nearly blank: {differing} of {total} pixels differ from the background"
    );
    assert!(distinct.len() > 50, "screenshot has only {} colours", distinct.len());
    assert!(pendulum > 100, "the pendulum (vermillion) covers only {pendulum} pixels");
    assert!(arm > 100, "the arm (blue) covers only {arm} pixels");
    // The midpoint of the pendulum as the page projected it is pendulum-coloured.
    let dom = headless(
        &chromium,
        profile.path(),
        &["--dump-dom".into(), "--window-size=1000,700".into()],
        &file_url(&single, SHOT),
    );
    let pose = &drawn_poses(&dom)[0];
    let s = |k: &str, i: usize| pose["screen"][k][i].as_f64().expect("screen coordinate");
    let (mx, my) = ((s("arm_tip", 0) + s("pendulum_tip", 0)) / 2.0, (s("arm_tip", 1) + s("pendulum_tip", 1)) / 2.0);
    assert!(
        mx > 0.0 && my > 0.0 && mx < f64::from(cw) && my < f64::from(ch),
        "pendulum midpoint ({mx}, {my}) off screen"
    );
    let hit = (-2..=2)
        .flat_map(|dx| (-2..=2).map(move |dy| (dx, dy)))
        .any(|(dx, dy)| near(pixel((mx as i64 + dx) as u32, (my as i64 + dy) as u32), [213, 94, 0], 12));
    assert!(hit, "no pendulum colour at its projected midpoint ({mx:.0}, {my:.0}): {:?}", pixel(mx as u32, my as u32));
}
