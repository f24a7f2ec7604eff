//! `cargo xtask bench-embree`: rt's mesh rays beside Embree's, the same rays through
//! the same triangles in one run (rt: `crates/rt-scene/examples/embree_rays.rs`;
//! Embree: our C++ driver `xtask/embree/driver.cpp`, built here with g++ against
//! Debian's `libembree-dev`). The ray sets are those of `../shared/bench-rays.md`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::system::{apt_install, run};

/// Debian's packages the comparison needs: Embree's headers and library, g++, and
/// the bunny of glmark2's data.
const PACKAGES: [&str; 3] = ["libembree-dev", "g++", "glmark2-data"];
const EMBREE_HEADER: &str = "/usr/include/embree3/rtcore.h";
const GLMARK2_BUNNY: &str = "/usr/share/glmark2/models/bunny.obj";

/// One line of a tracer's output: `set NAME threads T mrays M hits H build_s B
/// bytes_per_tri P`.
#[derive(Clone, Debug)]
struct Figure {
    set: String,
    threads: u32,
    mrays: f64,
    hits: u64,
    build_s: f64,
    bytes_per_tri: f64,
    /// rt's packets: the rays whose answer differs from the single ray's (0 when absent).
    differ_from_single: u64,
}

fn parse(stdout: &str) -> Result<Vec<Figure>, String> {
    stdout
        .lines()
        .filter(|l| l.starts_with("set "))
        .map(|line| {
            let w: Vec<&str> = line.split_whitespace().collect();
            let field = |key: &str| -> Result<&str, String> {
                w.iter()
                    .position(|x| *x == key)
                    .and_then(|i| w.get(i + 1).copied())
                    .ok_or_else(|| format!("no `{key}` in `{line}`"))
            };
            let num = |key: &str| -> Result<f64, String> {
                field(key)?
                    .parse()
                    .map_err(|e| format!("`{key}` in `{line}`: {e}"))
            };
            Ok(Figure {
                set: field("set")?.to_string(),
                threads: num("threads")? as u32,
                mrays: num("mrays")?,
                hits: num("hits")? as u64,
                build_s: num("build_s")?,
                bytes_per_tri: num("bytes_per_tri")?,
                differ_from_single: num("differ_from_single").unwrap_or(0.0) as u64,
            })
        })
        .collect()
}

/// Installs the Debian packages if the files they bring are missing; says so, and
/// stops with the reason where that cannot be done (no root, no apt).
fn ensure_packages() -> Result<(), String> {
    let have_gxx = run(Command::new("g++").arg("--version")).is_ok();
    if Path::new(EMBREE_HEADER).exists() && Path::new(GLMARK2_BUNNY).exists() && have_gxx {
        return Ok(());
    }
    apt_install("bench-embree", &PACKAGES, "Embree 3, g++, glmark2's bunny")
}

/// The hit distances a tracer wrote (`f32`, infinity for a miss).
fn read_t(path: &Path) -> Result<Vec<f32>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect())
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Runs the comparison with `ours`, the built `embree_rays` example, and with
/// `baseline`, another build of it (say, from before a change), if given. `models`
/// are (name, mesh file); `runs` repetitions, each running every tracer at 1 and 2
/// threads, taking turns to go first.
pub(crate) fn bench_embree(
    root: &Path,
    ours: &Path,
    baseline: Option<&Path>,
    models: &[(&str, PathBuf)],
    runs: usize,
) -> Result<(), String> {
    ensure_packages()?;
    let work = root.join("target/embree");
    std::fs::create_dir_all(&work).map_err(|e| format!("{}: {e}", work.display()))?;
    let driver = work.join("driver");
    run(Command::new("g++")
        .args(["-O3", "-march=native", "-std=c++17"])
        .arg(root.join("xtask/embree/driver.cpp"))
        .arg("-o")
        .arg(&driver)
        .args(["-lembree3", "-lpthread"]))?;
    let embree_version =
        run(Command::new("dpkg-query").args(["-W", "-f=${Version}", "libembree-dev"]))
            .unwrap_or_else(|_| "?".into());
    println!(
        "closest hit, Mrays/s (median of {runs} interleaved runs, each the median of 5 passes); \
         Embree {embree_version} rtcIntersect1 and rtcIntersect8, medium build quality, -O3 -march=native; \
         rt8: Mesh::closest_triangles, packets of 8 consecutive rays"
    );
    println!(
        "{:<24} {:>3} {:>8} {:>8} {:>8} {:>8} {:>10} {:>11}{}",
        "case",
        "thr",
        "rt",
        "Embree",
        "rt8",
        "Embree8",
        "rt/Embree",
        "rt8/Embree8",
        if baseline.is_some() {
            "     base   rt/base"
        } else {
            ""
        }
    );
    let mut builds = Vec::new();
    for (name, model) in models {
        let dir = work.join(name);
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        run(Command::new(ours).arg(model).arg(&dir).arg("export"))?;
        // The baseline traces the same files in a folder of its own, so that its
        // hit files do not replace ours.
        let base_dir = dir.join("baseline");
        if baseline.is_some() {
            std::fs::create_dir_all(&base_dir)
                .map_err(|e| format!("{}: {e}", base_dir.display()))?;
            for file in ["mesh.bin", "camera.rays", "incoherent.rays"] {
                std::fs::copy(dir.join(file), base_dir.join(file))
                    .map_err(|e| format!("{}: {e}", base_dir.join(file).display()))?;
            }
        }
        // (set, threads) -> per-run figures of rt, Embree, Embree's packets, the
        // baseline, rt's packets, the baseline's packets (rt's `NAME-8` sets).
        let mut figures: BTreeMap<(String, u32), [Vec<Figure>; 6]> = BTreeMap::new();
        for r in 0..runs {
            for threads in [1u32, 2] {
                let t = threads.to_string();
                let mut rt_cmd = Command::new(ours);
                rt_cmd.arg(model).arg(&dir).args(["trace", &t]);
                let mut e1 = Command::new(&driver);
                e1.arg(&dir).arg(&t);
                let mut e8 = Command::new(&driver);
                e8.arg(&dir).arg(&t).arg("packets");
                let mut base_cmd = baseline.map(Command::new);
                if let Some(cmd) = &mut base_cmd {
                    cmd.arg(model).arg(&base_dir).args(["trace", &t]);
                }
                let mut order: Vec<(usize, &mut Command)> =
                    vec![(0, &mut rt_cmd), (1, &mut e1), (2, &mut e8)];
                if let Some(cmd) = &mut base_cmd {
                    order.insert(1, (3, cmd));
                }
                if r % 2 == 1 {
                    order.reverse();
                }
                for (k, cmd) in order {
                    for mut f in parse(&run(cmd)?)? {
                        let k = match f.set.strip_suffix("-8") {
                            Some(set) => {
                                if f.differ_from_single != 0 {
                                    return Err(format!(
                                        "{name} {set}: {} rays' packet answers differ from their single-ray answers",
                                        f.differ_from_single
                                    ));
                                }
                                f.set = set.to_string();
                                if k == 0 { 4 } else { 5 }
                            }
                            None => k,
                        };
                        figures.entry((f.set.clone(), f.threads)).or_default()[k].push(f);
                    }
                }
            }
        }
        for ((set, threads), [rt, e1, e8, base, rt8, _]) in &figures {
            let m = |v: &[Figure]| median(v.iter().map(|f| f.mrays).collect());
            let ratios_of = |ours: &[Figure], theirs: &[Figure]| {
                let r: Vec<f64> = ours
                    .iter()
                    .zip(theirs)
                    .map(|(a, b)| a.mrays / b.mrays)
                    .collect();
                let lo = r.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = r.iter().copied().fold(0.0, f64::max);
                format!("{lo:.2}-{hi:.2}")
            };
            let ratios = |theirs: &[Figure]| ratios_of(rt, theirs);
            let base_columns = if base.is_empty() {
                String::new()
            } else {
                format!(" {:>8.2} {:>9}", m(base), ratios(base))
            };
            println!(
                "{:<24} {:>3} {:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>10} {:>11}{base_columns}",
                format!("{name} {set}"),
                threads,
                m(rt),
                m(e1),
                m(rt8),
                m(e8),
                ratios(e1),
                ratios_of(rt8, e8)
            );
            if rt[0].hits != e1[0].hits {
                println!(
                    "  hits differ: rt {} against Embree {}",
                    rt[0].hits, e1[0].hits
                );
            }
        }
        // Agreement ray by ray, from the last run's files.
        for set in ["camera", "incoherent"] {
            let a = read_t(&dir.join(format!("rt-{set}.t")))?;
            let b = read_t(&dir.join(format!("embree-{set}.t")))?;
            let c = read_t(&dir.join(format!("embree-{set}-8.t")))?;
            let disagree = a
                .iter()
                .zip(&b)
                .filter(|(x, y)| x.is_finite() != y.is_finite())
                .count();
            let packets = b
                .iter()
                .zip(&c)
                .filter(|(x, y)| x.is_finite() != y.is_finite())
                .count();
            let farther = a
                .iter()
                .zip(&b)
                .filter(|(x, y)| x.is_finite() && y.is_finite() && **y > **x * (1.0 + 1e-4))
                .count();
            println!(
                "  {name} {set}: {} rays, hit/miss differ on {disagree} (Embree's packets against its single rays: {packets}); Embree farther than rt by > 1e-4 on {farther}",
                a.len()
            );
        }
        // Where the two disagree, an f64 brute force over every triangle says who
        // is right.
        for line in run(Command::new(ours).arg(model).arg(&dir).arg("check"))?.lines() {
            let w: Vec<&str> = line.split_whitespace().collect();
            if let ["check", set, "differ", d, "rt_right", r, "embree_right", e] = w[..] {
                println!(
                    "  {name} {set}: where rt and Embree differ ({d} rays), an f64 brute force agrees with rt on {r}, with Embree on {e}"
                );
            }
        }
        for threads in [1u32, 2] {
            let key = ("camera".to_string(), threads);
            if let Some([rt, e1, _, base, ..]) = figures.get(&key) {
                let b = |v: &[Figure]| median(v.iter().map(|f| f.build_s).collect());
                let base_build = if base.is_empty() {
                    String::new()
                } else {
                    format!(" (baseline {:.3} s)", b(base))
                };
                builds.push(format!(
                    "{name} at {threads} thread(s): build rt {:.3} s{base_build}, Embree {:.3} s; held bytes a triangle rt {:.1}, Embree {:.1}",
                    b(rt),
                    b(e1),
                    rt[0].bytes_per_tri,
                    e1[0].bytes_per_tri
                ));
            }
        }
    }
    for line in builds {
        println!("{line}");
    }
    Ok(())
}

/// The bunny the comparison uses besides the dragon.
pub(crate) fn glmark2_bunny() -> PathBuf {
    PathBuf::from(GLMARK2_BUNNY)
}
