//! `cargo xtask bench-peers`: whole renders by rt beside POV-Ray 3.7 and Tachyon,
//! the same scene written by us in each renderer's own format (`peers/scene.rs`;
//! the bunny's mesh in `peers/mesh.rs`), timed in interleaved runs at 1 and 2
//! threads.
//!
//! Timing: wall time is `Instant` around the whole process, start to exit. CPU
//! time is the whole process's user plus system time, read as the change in this
//! process's `cutime` and `cstime` (fields 16 and 17 of `/proc/self/stat`, see
//! proc(5)) across the child's run: the kernel adds a child's times there when
//! it is waited for, which `Command::output` does before it returns. They count
//! in clock ticks (`getconf CLK_TCK`, 100 a second here), so the CPU times are
//! good to 10 ms. Both times include reading the scene (for the bunny, POV-Ray's
//! and Tachyon's text files of the mesh; rt's binary PLY) and writing the PNG.
//! The machine's other load is measured beside each run (its busy time in
//! `/proc/stat` less the render's own) and printed, as the cores other processes
//! kept busy on average, since on a shared machine it is what makes runs differ.
//! POV-Ray 3.7 also spends about 0.65 s of every run idle, whatever the scene (a
//! 16 x 12 image of one sphere: 0.70 s wall, 0.01 s CPU, here); its wall times
//! include that, its CPU times do not.

mod mesh;
mod scene;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use crate::system::{apt_install, run};
use scene::Scene;

/// The scenes `--scenes` may name.
const SCENES: [&str; 2] = ["spheres", "bunny"];

/// What `cargo xtask bench-peers` was asked to do.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Options {
    /// Interleaved runs of every renderer at every thread count.
    runs: usize,
    /// The scenes, among [`SCENES`].
    scenes: Vec<String>,
    /// Width and height, instead of the scenes' own 1024 x 768.
    size: Option<(u32, u32)>,
    /// Samples a pixel: a square, `aa * aa`.
    spp: u32,
}

impl Options {
    /// Reads `[--runs N] [--scenes spheres,bunny] [--size WxH] [--spp 16]`.
    pub(crate) fn parse(args: &[String]) -> Result<Options, String> {
        let mut options = Options {
            runs: 3,
            scenes: SCENES.map(String::from).to_vec(),
            size: None,
            spp: 16,
        };
        let mut it = args.iter();
        while let Some(arg) = it.next() {
            let mut value = || {
                it.next()
                    .map(String::as_str)
                    .ok_or_else(|| format!("bench-peers: {arg} needs a value"))
            };
            match arg.as_str() {
                "--runs" => {
                    let v = value()?;
                    options.runs =
                        v.parse().ok().filter(|&n| n > 0).ok_or_else(|| {
                            format!("--runs {v}: expected a whole number above 0")
                        })?;
                }
                "--scenes" => {
                    let v = value()?;
                    options.scenes = v.split(',').map(String::from).collect();
                    if let Some(bad) = options
                        .scenes
                        .iter()
                        .find(|s| !SCENES.contains(&s.as_str()))
                    {
                        return Err(format!(
                            "--scenes: unknown scene `{bad}` (expected {})",
                            SCENES.join(", ")
                        ));
                    }
                }
                "--size" => {
                    let v = value()?;
                    let size = v
                        .split_once('x')
                        .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
                        .filter(|&(w, h): &(u32, u32)| w > 0 && h > 0 && w <= 16_384 && h <= 16_384)
                        .ok_or_else(|| {
                            format!(
                                "--size {v}: expected WIDTHxHEIGHT, each 1 to 16384, as 1024x768"
                            )
                        })?;
                    options.size = Some(size);
                }
                "--spp" => {
                    let v = value()?;
                    let spp: u32 = v
                        .parse()
                        .ok()
                        .filter(|&n| (1..=1024).contains(&n))
                        .ok_or_else(|| {
                            format!("--spp {v}: expected a whole number from 1 to 1024")
                        })?;
                    if aa_of(spp).is_none() {
                        return Err(format!(
                            "--spp {spp}: rt and POV-Ray sample a square grid (aa x aa), so the \
                             samples a pixel must be a square, as 4, 9 or 16"
                        ));
                    }
                    options.spp = spp;
                }
                other => return Err(format!("bench-peers: unknown argument `{other}`")),
            }
        }
        Ok(options)
    }
}

/// The side of the square grid of `spp` samples, if `spp` is a square.
fn aa_of(spp: u32) -> Option<u32> {
    (1..=32).find(|a| a * a == spp)
}

/// The bunny the mesh scene subdivides: glmark2's Stanford bunny (69,666
/// triangles), from Debian's `glmark2-data`, the one `bench-embree` uses.
fn bunny_obj() -> PathBuf {
    crate::embree::glmark2_bunny()
}

/// Installs Debian's `povray` and `tachyon` (and, for the bunny scene,
/// `glmark2-data`) where their programs or files are missing. It takes root and
/// apt-get; without either it installs nothing and says which is missing.
pub(crate) fn ensure_packages(options: &Options) -> Result<(), String> {
    let bunny = options.scenes.iter().any(|s| s == "bunny");
    // (package, whether it is needed and missing, what it brings)
    let wanted = [
        (
            "povray",
            !Path::new("/usr/bin/povray").exists(),
            "POV-Ray 3.7",
        ),
        (
            "tachyon",
            !Path::new("/usr/bin/tachyon").exists(),
            "Tachyon",
        ),
        (
            "glmark2-data",
            bunny && !bunny_obj().exists(),
            "glmark2's bunny model",
        ),
    ];
    let missing: Vec<(&str, &str)> = wanted
        .iter()
        .filter(|(_, missing, _)| *missing)
        .map(|&(package, _, what)| (package, what))
        .collect();
    if missing.is_empty() {
        return Ok(());
    }
    let packages: Vec<&str> = missing.iter().map(|(p, _)| *p).collect();
    let what: Vec<&str> = missing.iter().map(|(_, w)| *w).collect();
    apt_install("bench-peers", &packages, &what.join(", "))
}

/// A renderer the benchmark runs.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Renderer {
    /// This project's `rt`, the release build.
    Rt,
    /// POV-Ray 3.7, Debian's `povray`.
    PovRay,
    /// Tachyon 0.99, Debian's `tachyon`.
    Tachyon,
}

/// The renderers in the order each run takes them.
const RENDERERS: [Renderer; 3] = [Renderer::Rt, Renderer::PovRay, Renderer::Tachyon];

impl Renderer {
    /// The name the table shows.
    fn name(self) -> &'static str {
        match self {
            Renderer::Rt => "rt",
            Renderer::PovRay => "POV-Ray",
            Renderer::Tachyon => "Tachyon",
        }
    }

    /// The command that renders `scene` (whose files are in `dir`) on `threads`
    /// threads into `dir/NAME-RENDERER.png`.
    fn command(self, rt: &Path, dir: &Path, scene: &Scene, threads: u32) -> Command {
        let name = scene.name;
        let out = |tag: &str| format!("{name}-{tag}.png");
        let mut cmd;
        match self {
            Renderer::Rt => {
                cmd = Command::new(rt);
                cmd.arg("render")
                    .arg(format!("{name}.toml"))
                    .arg("-o")
                    .arg(out("rt"))
                    .args(["--threads", &threads.to_string(), "--quiet"]);
            }
            Renderer::PovRay => {
                cmd = Command::new("povray");
                cmd.arg(format!("+I{name}.pov"))
                    .arg(format!("+O{}", out("povray")))
                    .arg(format!("+W{}", scene.width))
                    .arg(format!("+H{}", scene.height))
                    // PNG, no display window, no pause, no verbose log; the PNG
                    // holds sRGB values, as rt's.
                    .args(["+FN", "-D", "-P", "-V", "File_Gamma=sRGB"])
                    .arg(format!("+WT{threads}"))
                    .args(povray_sampling(scene.aa));
            }
            Renderer::Tachyon => {
                cmd = Command::new("tachyon");
                cmd.arg(format!("{name}.dat"))
                    .args(["-o", &out("tachyon"), "-format", "PNG"])
                    .args(["-numthreads", &threads.to_string()])
                    .args(["-aasamples", &(scene.aa * scene.aa - 1).to_string()])
                    // Tachyon writes linear values unless asked for a gamma curve;
                    // rt's and POV-Ray's PNGs are sRGB, close to gamma 2.2. Its gamma
                    // option also divides the image by its brightest value first
                    // (`rt_image_gamma` sets RT_IMAGE_NORMALIZE | RT_IMAGE_GAMMA), so
                    // where a highlight passes 1 its picture is a little darker.
                    .args(["-gamma", "2.2"]);
            }
        }
        cmd.current_dir(dir);
        cmd
    }
}

/// POV-Ray's options for `aa * aa` samples a pixel on a regular grid.
///
/// POV-Ray 3.7's non-adaptive method (`+AM1`) traces each pixel's centre, and
/// supersamples a pixel whose colour differs from its left or top neighbour's by
/// at least the threshold (its documentation: "if the anti-aliasing threshold is
/// 0.0 then every pixel is super-sampled"), with a grid of `+R` x `+R` rays,
/// averaged with the centre ray (`TraceTask::SupersampleOnePixel` divides by
/// `depth * depth + 1`). So `+A0.0 +AM1 +R4 -J` is 17 camera rays a pixel on
/// rt's 4 x 4 grid plus the centre: 1/16 more than rt's 16. POV-Ray cannot take
/// exactly 16 (`+R` is a side, and the centre always counts). `-J` turns jitter
/// off: a regular grid, as rt's.
fn povray_sampling(aa: u32) -> Vec<String> {
    if aa == 1 {
        vec!["-A".into()]
    } else {
        vec![
            "+A0.0".into(),
            "+AM1".into(),
            format!("+R{aa}"),
            "-J".into(),
        ]
    }
}

/// The camera rays a pixel each renderer traces for `aa * aa` samples.
fn camera_rays(renderer: Renderer, aa: u32) -> u32 {
    match renderer {
        Renderer::PovRay if aa > 1 => aa * aa + 1,
        _ => aa * aa,
    }
}

/// One timed render.
#[derive(Clone, Copy, Debug)]
struct Timing {
    /// Seconds from start to exit.
    wall: f64,
    /// Seconds of CPU, user and system, of the whole process.
    cpu: f64,
    /// The cores other processes kept busy meanwhile, on average: the machine's
    /// busy time (`/proc/stat`) less the render's, over the wall time.
    others: f64,
}

/// The whole machine's busy time so far, in clock ticks: the first line of
/// `/proc/stat` (user, nice, system, idle, iowait, irq, softirq, steal, ...; see
/// proc(5)) less idle and iowait.
fn machine_busy_ticks() -> Result<u64, String> {
    let stat = std::fs::read_to_string("/proc/stat")
        .map_err(|e| format!("cannot read /proc/stat for the machine's load: {e}"))?;
    let line = stat
        .lines()
        .find(|l| l.starts_with("cpu "))
        .ok_or("/proc/stat: no `cpu` line")?;
    let ticks: Vec<u64> = line
        .split_whitespace()
        .skip(1)
        .take(8)
        .map(|w| {
            w.parse()
                .map_err(|_| format!("/proc/stat: `{w}` is not a count"))
        })
        .collect::<Result<_, _>>()?;
    let [user, nice, system, _idle, _iowait, irq, softirq, steal] = ticks[..] else {
        return Err(format!("/proc/stat: too few fields in `{line}`"));
    };
    Ok(user + nice + system + irq + softirq + steal)
}

/// This process's children's CPU time so far, in clock ticks: `cutime + cstime`
/// from `/proc/self/stat`.
fn children_ticks() -> Result<u64, String> {
    let stat = std::fs::read_to_string("/proc/self/stat")
        .map_err(|e| format!("cannot read /proc/self/stat for the CPU times: {e}"))?;
    // The fields after the command name, which is in parentheses and may hold
    // spaces, start at field 3 (the state).
    let rest = stat
        .rsplit_once(')')
        .map(|(_, rest)| rest)
        .ok_or("/proc/self/stat: no `)` after the command name")?;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let field = |n: usize| -> Result<u64, String> {
        fields
            .get(n - 3)
            .and_then(|f| f.parse().ok())
            .ok_or_else(|| format!("/proc/self/stat: no field {n}"))
    };
    Ok(field(16)? + field(17)?)
}

/// Clock ticks a second, as `/proc` counts CPU time.
fn ticks_per_second() -> f64 {
    run(Command::new("getconf").arg("CLK_TCK"))
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(100.0)
}

/// Runs `cmd` to completion, its output kept only for an error, and times it.
fn timed(cmd: &mut Command, ticks: f64) -> Result<Timing, String> {
    let before = children_ticks()?;
    let busy_before = machine_busy_ticks()?;
    let start = Instant::now();
    let out = cmd
        .output()
        .map_err(|e| format!("cannot run {cmd:?}: {e}"))?;
    let wall = start.elapsed().as_secs_f64();
    let after = children_ticks()?;
    let busy = machine_busy_ticks()? - busy_before;
    if !out.status.success() {
        return Err(format!(
            "{cmd:?} failed ({}):\n{}{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let own = after - before;
    Ok(Timing {
        wall,
        cpu: own as f64 / ticks,
        others: busy.saturating_sub(own) as f64 / ticks / wall,
    })
}

/// The smallest and the median of `v` (the upper median for an even count).
fn min_median(v: &[f64]) -> (f64, f64) {
    let mut v = v.to_vec();
    crate::min_median(&mut v)
}

/// Builds the scene `name` at the size and sampling asked.
fn build_scene(name: &str, options: &Options) -> Result<Scene, String> {
    let mut scene = match name {
        "spheres" => scene::spheres(),
        _ => {
            let path = bunny_obj();
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            let mesh =
                mesh::Mesh::from_obj(&text).map_err(|e| format!("{}: {e}", path.display()))?;
            let fine = mesh.subdivided();
            let closed = |m: &mesh::Mesh| if m.is_closed() { "closed" } else { "open" };
            println!(
                "\nbunny: {} ({} triangles, {}), subdivided 1-to-4 at edge midpoints: {} triangles, {}",
                path.display(),
                mesh.triangles.len(),
                closed(&mesh),
                fine.triangles.len(),
                closed(&fine)
            );
            scene::bunny(fine)
        }
    };
    if let Some((w, h)) = options.size {
        scene.width = w;
        scene.height = h;
    }
    scene.aa = aa_of(options.spp).unwrap_or(4);
    Ok(scene)
}

/// Writes the scene's three files (and its meshes' PLY files) into `dir`.
fn write_scene(scene: &Scene, dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let write = |file: String, text: String| {
        let path = dir.join(file);
        std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
    };
    for object in &scene.objects {
        if let scene::Shape::Mesh(m) = &object.shape {
            m.mesh.write_ply(&m.normals, &dir.join(&m.ply))?;
        }
    }
    write(format!("{}.toml", scene.name), scene::rt_toml(scene))?;
    write(format!("{}.pov", scene.name), scene::povray_sdl(scene))?;
    write(format!("{}.dat", scene.name), scene::tachyon_dat(scene))
}

/// The installed version of a Debian package, or `?`.
fn package_version(package: &str) -> String {
    run(Command::new("dpkg-query").args(["-W", "-f=${Version}", package]))
        .unwrap_or_else(|_| "?".into())
}

/// Renders each of `options.scenes` with rt (the binary `rt`), POV-Ray and
/// Tachyon, `options.runs` times at 1 and 2 threads, interleaved (rt, POV-Ray,
/// Tachyon at 1 thread, then the three at 2, then the next run), after one
/// untimed render each that checks that all three work and fills the file cache;
/// prints the times and their ratios. The files go into `root/target/peers/`.
pub(crate) fn bench_peers(root: &Path, rt: &Path, options: &Options) -> Result<(), String> {
    let ticks = ticks_per_second();
    println!(
        "whole renders, {} interleaved run{}: rt {}, POV-Ray {} (Debian povray), Tachyon {} (Debian tachyon)",
        options.runs,
        if options.runs == 1 { "" } else { "s" },
        rt.display(),
        package_version("povray"),
        package_version("tachyon")
    );
    println!(
        "wall: start to exit; cpu: user + system of the whole process (/proc/self/stat children times, 1/{ticks} s);\n\
         others: cores other processes kept busy meanwhile (/proc/stat), median: above about 0.1 the times are disturbed"
    );
    for name in &options.scenes {
        let scene = build_scene(name, options)?;
        let dir = root.join("target/peers").join(scene.name);
        write_scene(&scene, &dir)?;
        for renderer in RENDERERS {
            timed(&mut renderer.command(rt, &dir, &scene, 2), ticks)?;
        }
        let mut times: [[Vec<Timing>; 3]; 2] = Default::default();
        for _ in 0..options.runs {
            for threads in [1u32, 2] {
                for (r, renderer) in RENDERERS.iter().enumerate() {
                    let t = timed(&mut renderer.command(rt, &dir, &scene, threads), ticks)?;
                    times[threads as usize - 1][r].push(t);
                }
            }
        }
        print_scene(&scene, &dir, &times);
    }
    Ok(())
}

/// Prints a scene's table: per thread count and renderer, the smallest and the
/// median wall and CPU times; the ratios of rt's medians to the others', and of its
/// minima to theirs; each
/// renderer's speed-up at 2 threads. `times[threads - 1][renderer]`.
fn print_scene(scene: &Scene, dir: &Path, times: &[[Vec<Timing>; 3]; 2]) {
    let aa = scene.aa;
    let triangles = match scene.triangles() {
        0 => String::new(),
        n => format!(", {n} triangles"),
    };
    println!(
        "\n{} ({}x{}{triangles}, {} samples a pixel, depth {}; camera rays a pixel: rt {}, POV-Ray {}, Tachyon {})",
        scene.name,
        scene.width,
        scene.height,
        aa * aa,
        scene.max_depth,
        camera_rays(Renderer::Rt, aa),
        camera_rays(Renderer::PovRay, aa),
        camera_rays(Renderer::Tachyon, aa),
    );
    println!(
        "{:<4} {:<8} {:>9} {:>9} {:>9} {:>9} {:>7}",
        "thr", "renderer", "wall min", "wall med", "cpu min", "cpu med", "others"
    );
    // medians[threads - 1][renderer] = (wall, cpu), and the same of the minima
    let mut medians = [[(0.0, 0.0); 3]; 2];
    let mut minima = [[(0.0, 0.0); 3]; 2];
    for (t, (row, least)) in medians.iter_mut().zip(&mut minima).enumerate() {
        for (r, renderer) in RENDERERS.iter().enumerate() {
            let runs = &times[t][r];
            let (wall_min, wall_med) = min_median(&runs.iter().map(|x| x.wall).collect::<Vec<_>>());
            let (cpu_min, cpu_med) = min_median(&runs.iter().map(|x| x.cpu).collect::<Vec<_>>());
            let (_, others) = min_median(&runs.iter().map(|x| x.others).collect::<Vec<_>>());
            row[r] = (wall_med, cpu_med);
            least[r] = (wall_min, cpu_min);
            println!(
                "{:<4} {:<8} {:>8.2}s {:>8.2}s {:>8.2}s {:>8.2}s {:>7.2}",
                t + 1,
                renderer.name(),
                wall_min,
                wall_med,
                cpu_min,
                cpu_med,
                others
            );
        }
    }
    // On a shared machine the minima are the runs least disturbed by others: their
    // ratios beside the medians' show how far the load moved the answer.
    for (which, table) in [("medians", &medians), ("minima", &minima)] {
        for (t, [rt, pov, tachyon]) in table.iter().enumerate() {
            println!(
                "{} thread{}: rt/POV-Ray {:.2} (cpu {:.2}), rt/Tachyon {:.2} (cpu {:.2})  [ratios of {which}]",
                t + 1,
                if t == 0 { " " } else { "s" },
                rt.0 / pov.0,
                rt.1 / pov.1,
                rt.0 / tachyon.0,
                rt.1 / tachyon.1
            );
        }
    }
    let speedups: Vec<String> = RENDERERS
        .iter()
        .zip(medians[0].iter().zip(&medians[1]))
        .map(|(renderer, (one, two))| format!("{} {:.2}", renderer.name(), one.0 / two.0))
        .collect();
    println!(
        "2-thread speed-up (1t / 2t median wall): {}",
        speedups.join(", ")
    );
    println!(
        "images: {}",
        dir.join(format!("{}-{{rt,povray,tachyon}}.png", scene.name))
            .display()
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn options_default_to_three_runs_of_both_scenes_at_16_samples() {
        let o = Options::parse(&[]).unwrap();
        assert_eq!((o.runs, o.spp, o.size), (3, 16, None));
        assert_eq!(o.scenes, vec!["spheres", "bunny"]);
        let o = Options::parse(&args("--runs 1 --scenes bunny --size 320x240 --spp 9")).unwrap();
        assert_eq!((o.runs, o.spp, o.size), (1, 9, Some((320, 240))));
        assert_eq!(o.scenes, vec!["bunny"]);
    }

    #[test]
    fn bad_options_are_refused_with_the_reason() {
        for (bad, says) in [
            ("--spp 10", "must be a square"),
            ("--runs 0", "above 0"),
            ("--size 640", "WIDTHxHEIGHT"),
            ("--scenes spheres,teapot", "unknown scene `teapot`"),
            ("--threads 2", "unknown argument"),
            ("--runs", "needs a value"),
        ] {
            let err = Options::parse(&args(bad)).unwrap_err();
            assert!(err.contains(says), "{bad}: {err}");
        }
    }

    #[test]
    fn povray_traces_one_more_camera_ray_than_rt_when_it_supersamples() {
        assert_eq!(povray_sampling(4), ["+A0.0", "+AM1", "+R4", "-J"]);
        assert_eq!(camera_rays(Renderer::PovRay, 4), 17);
        assert_eq!(camera_rays(Renderer::Rt, 4), 16);
        assert_eq!(camera_rays(Renderer::Tachyon, 4), 16);
        assert_eq!(povray_sampling(1), ["-A"]);
        assert_eq!(camera_rays(Renderer::PovRay, 1), 1);
    }

    #[test]
    #[cfg(target_os = "linux")]
    fn the_children_times_and_the_machine_load_are_read_from_proc() {
        // A child that does nothing adds little; the readings work and do not go back.
        let (before, busy) = (children_ticks().unwrap(), machine_busy_ticks().unwrap());
        Command::new("true").status().unwrap();
        assert!(children_ticks().unwrap() >= before);
        assert!(machine_busy_ticks().unwrap() >= busy);
    }
}
