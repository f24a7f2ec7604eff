//! Mesh ray-throughput benchmark: `cargo run --release -p rt-scene --example
//! mesh_bench -- MODEL.ply[.gz]` (or `cargo xtask bench-meshes`, which runs it once per
//! model so each gets its own peak-memory figure).
//!
//! For one model it reports: import time; mesh build time (BVH and all) at 1 and 2
//! threads with our builder and with obvhs's PLOC builder; Mrays/s of our closest-hit
//! query at 1 and 2 threads for two ray sets on the mesh in the layout its size gets
//! by default (see `rt_geom::mesh::COMPACT_FROM`), and beside them, in the same run,
//! our closest hit on the mesh in the other layout and on a mesh whose tree obvhs's
//! PLOC builder made, and obvhs's own CWBVH (its builder, its traversal) of the same rays with its
//! bare `f32` Möller-Trumbore triangle test, so the cost of our layers shows as a
//! ratio; the
//! process's peak memory per triangle while importing and building (the peak resident
//! set above the one before the import, once the costs that do not grow with the mesh,
//! the thread pool and the import's code, are in place: see `warm_up`); and the memory
//! the built mesh holds per triangle. The four traversals of a ray set take turns,
//! five rounds each, and each reports its best round (see `throughputs`).
//!
//! Ray sets (fixed, seeded):
//! - camera: 1024 x 1024 pinhole, one ray per pixel centre, vertical field of view 40
//!   degrees, looking at the box centre `c` from `c + normalize(0.35, 0.25, 1) * 0.75 r
//!   / sin(20 degrees)` (`r` half the box diagonal), up +y;
//! - incoherent: 1,048,576 rays from points uniform on the sphere of radius `1.5 r`
//!   around `c`, each aimed at a uniform random point in the box.
#![allow(missing_docs)]

use obvhs::BvhBuildParams;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::ray::{Ray as Ray32, RayHit};
use obvhs::triangle::Triangle;
use rayon::prelude::*;
use rt_geom::Mesh;
use rt_geom::mesh::BvhKind;
use rt_geom::mesh::triangle::WatertightRay;
use rt_math::Ray;
use rt_scene::{ImportOptions, load_mesh};
use std::path::Path;
use std::time::{Duration, Instant};

#[path = "common/rays.rs"]
mod rays;

/// A traversal under test: traces one ray, returns whether it hit.
type Trace<'a> = &'a (dyn Fn(&Ray) -> bool + Sync);

/// Runs each of `traces` over every ray on a pool of `threads`; returns for each its
/// Mrays/s and its number of hits (a checksum that also keeps the work from being
/// optimised away). The traces take turns, one pass over the rays each per round, and
/// each keeps its best round: the machine is shared and noisy, and a burst of noise
/// then slows one round of every trace rather than every round of one, so the ratios
/// between them are measured side by side.
fn throughputs(rays: &[Ray], threads: usize, traces: &[Trace]) -> Vec<(f64, usize)> {
    const ROUNDS: usize = 5;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut best = vec![Duration::MAX; traces.len()];
    let mut hits = vec![0; traces.len()];
    for _ in 0..ROUNDS {
        for (k, trace) in traces.iter().enumerate() {
            let start = Instant::now();
            hits[k] = pool.install(|| {
                rays.par_chunks(4096)
                    .map(|c| c.iter().filter(|r| trace(r)).count())
                    .sum()
            });
            best[k] = best[k].min(start.elapsed());
        }
    }
    best.iter()
        .zip(hits)
        .map(|(t, h)| (rays.len() as f64 / t.as_secs_f64() / 1e6, h))
        .collect()
}

/// A line of `/proc/self/status` in bytes (`VmHWM`: peak resident set, `VmRSS`: now).
fn status_bytes(key: &str) -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with(key))?;
    Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
}

/// Imports the model with a fresh peak-memory mark (Linux: writing 5 to
/// `/proc/self/clear_refs` resets `VmHWM` to the current resident set); returns the
/// mesh, the import time and the peak memory above the resident set before, in bytes.
fn import_measured(path: &str, compact: bool) -> (Mesh, Duration, u64) {
    // Freed memory goes back to the system only in part; measure from what is
    // resident now.
    let reset = std::fs::write("/proc/self/clear_refs", "5").is_ok();
    let before = status_bytes("VmRSS:").unwrap_or(0);
    let start = Instant::now();
    let options = ImportOptions::default()
        .with_skip_degenerate_faces(true)
        .with_compact(compact);
    let imported =
        load_mesh(Path::new(path), &options).unwrap_or_else(|e| panic!("{}", e.one_line()));
    let time = start.elapsed();
    let peak = if reset {
        status_bytes("VmHWM:").unwrap_or(0).saturating_sub(before)
    } else {
        0
    };
    (imported.mesh, time, peak)
}

/// Imports a tetrahedron in the model's format (by its name: OBJ or ASCII PLY,
/// gzip-compressed or not), in both layouts, through the file path a model takes.
fn warm_up(model: &str) {
    let lower = model.to_ascii_lowercase();
    let gz = lower.ends_with(".gz");
    let (ext, text) = if lower.trim_end_matches(".gz").ends_with(".obj") {
        (
            "obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
        )
    } else {
        (
            "ply",
            "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
             property float z\nelement face 4\nproperty list uchar int vertex_indices\n\
             end_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
        )
    };
    let bytes = if gz {
        use std::io::Write;
        let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
        encoder.write_all(text.as_bytes()).unwrap();
        encoder.finish().unwrap()
    } else {
        text.as_bytes().to_vec()
    };
    let dir = tempfile::tempdir().unwrap();
    let file = dir
        .path()
        .join(format!("warm-up.{ext}{}", if gz { ".gz" } else { "" }));
    std::fs::write(&file, bytes).unwrap();
    for compact in [true, false] {
        let options = ImportOptions::default().with_compact(compact);
        let imported = load_mesh(&file, &options).unwrap_or_else(|e| panic!("{}", e.one_line()));
        std::hint::black_box(imported);
    }
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("usage: mesh_bench MODEL.ply[.gz]");

    // What an import costs whatever the mesh's size is the process's, not the mesh's:
    // the thread pool the BVH builder runs on (each worker with its allocator arena),
    // and the pages of code an import runs, read in on their first use (about 0.5 MB,
    // half the peak of importing a 100-triangle PLY file). Both are in place before
    // memory is measured, so the figures per triangle are what each triangle adds.
    rayon::broadcast(|_| std::hint::black_box(vec![0u8; 64]));
    warm_up(&path);
    // `MESH_BENCH_IMPORT_ONLY=compact` (or `fast`): import in that layout and stop
    // (to profile the import's memory, e.g. with `valgrind --tool=massif`).
    if let Some(layout) = std::env::var_os("MESH_BENCH_IMPORT_ONLY") {
        let compact = layout != "fast";
        let (mesh, _, peak) = import_measured(&path, compact);
        let layout = if compact { "compact" } else { "fast" };
        println!(
            "{layout} import: peak {} bytes per triangle",
            peak / mesh.triangle_count() as u64
        );
        return;
    }
    // Compact first, while the process is small; then the fast layout. "Ours" below
    // is the layout a mesh of this size gets without a choice, the other is beside it.
    let (compact, compact_time, compact_peak) = import_measured(&path, true);
    let (fast, fast_time, fast_peak) = import_measured(&path, false);
    let n = fast.triangle_count();
    let default_compact = n >= rt_geom::mesh::COMPACT_FROM;
    let (mesh, import_time, peak, other, other_peak, other_name) = if default_compact {
        (
            &compact,
            compact_time,
            compact_peak,
            &fast,
            fast_peak,
            "fast",
        )
    } else {
        (
            &fast,
            fast_time,
            fast_peak,
            &compact,
            compact_peak,
            "compact",
        )
    };
    // Build time alone: rebuild from the mesh's own points and triangles with our
    // builder and with obvhs's, at 1 and 2 threads (obvhs's PLOC runs on the rayon pool
    // where it can); the best of three runs each.
    let mut build_times = Vec::new();
    let mut ploc_mesh = None;
    for kind in [BvhKind::Wide, BvhKind::Ploc] {
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let best = (0..3)
                .map(|_| {
                    pool.install(|| {
                        let mut b = rt_geom::MeshBuilder::new().with_bvh(kind);
                        for (i, p) in mesh.points().iter().enumerate() {
                            b.add_point(i, *p).unwrap();
                        }
                        for i in 0..n {
                            b.add_triangle(mesh.triangle(i)).unwrap();
                        }
                        let start = Instant::now();
                        let built = b.build().unwrap();
                        let t = start.elapsed();
                        assert_eq!(built.triangle_count(), n);
                        (t, built)
                    })
                })
                .min_by_key(|(t, _)| *t)
                .unwrap();
            build_times.push(best.0);
            if kind == BvhKind::Ploc {
                ploc_mesh = Some(best.1);
            }
        }
    }
    // Our traversal over obvhs's tree, to tell the builders' trees apart.
    let ploc_mesh = ploc_mesh.expect("built above");

    let sets = rays::sets_for(mesh);

    // The baseline: obvhs's CWBVH over f32 triangles, its bare triangle test.
    let mut tris: Vec<Triangle> = (0..n)
        .map(|i| {
            let [a, b, cc] = mesh.triangle(i).map(|v| mesh.points()[v].as_vec3().into());
            Triangle {
                v0: a,
                v1: b,
                v2: cc,
            }
        })
        .collect();
    let mut core = Duration::ZERO;
    let bare = build_cwbvh_from_tris(&tris, BvhBuildParams::medium_build(), &mut core);
    tris = bare
        .primitive_indices
        .iter()
        .map(|&i| tris[i as usize])
        .collect();

    println!(
        "model {path}: {n} triangles, import {:.3} s\n  mesh build (BVH and all): ours {:.3} s (1 thread) / {:.3} s (2 threads), with obvhs's PLOC builder {:.3} s / {:.3} s",
        import_time.as_secs_f64(),
        build_times[0].as_secs_f64(),
        build_times[1].as_secs_f64(),
        build_times[2].as_secs_f64(),
        build_times[3].as_secs_f64()
    );
    println!(
        "  without a choice, a mesh of this size is built {} (compact from {} triangles)",
        if default_compact {
            "compact"
        } else {
            "in the fast layout"
        },
        rt_geom::mesh::COMPACT_FROM
    );
    for (name, rays) in &sets {
        for threads in [1, 2] {
            let ours = |ray: &Ray| mesh.closest_hit(ray, 0.0, f64::INFINITY).is_some();
            let small = |ray: &Ray| other.closest_hit(ray, 0.0, f64::INFINITY).is_some();
            let on_ploc = |ray: &Ray| ploc_mesh.closest_hit(ray, 0.0, f64::INFINITY).is_some();
            let theirs = |ray: &Ray| {
                let o = ray.origin.as_vec3();
                let d = ray.dir.as_vec3();
                let r32 = Ray32::new_inf(o.into(), d.into());
                let mut hit = RayHit::none();
                bare.ray_traverse(r32, &mut hit, |r, i| tris[i].intersect(r))
            };
            let measured = throughputs(rays, threads, &[&ours, &small, &on_ploc, &theirs]);
            let [
                (ours, ours_hits),
                (small, small_hits),
                (on_ploc, ploc_hits),
                (theirs, their_hits),
            ] = measured[..]
            else {
                unreachable!("four traces measured")
            };
            assert_eq!(ours_hits, ploc_hits, "both trees find the same hits");
            assert_eq!(ours_hits, small_hits, "both layouts find the same hits");
            println!(
                "  {name:<10} {threads} thread{}: ours {ours:7.2} Mrays/s ({other_name} {small:5.2}, on obvhs's tree {on_ploc:5.2}), bare obvhs {theirs:7.2} Mrays/s, ratio {:.2} ({other_name} {:.2}, on obvhs's tree {:.2}) (hits {ours_hits} / {their_hits})",
                if threads == 1 { " " } else { "s" },
                ours / theirs,
                small / theirs,
                on_ploc / theirs
            );
        }
        // Where ours and bare obvhs disagree on hit or miss (its f32 test is not
        // watertight, ours is in f64), the brute-force f64 test over every triangle
        // says who is right.
        let disagree: Vec<&Ray> = rays
            .par_iter()
            .filter(|r| {
                let o = r.origin.as_vec3();
                let d = r.dir.as_vec3();
                let mut hit = RayHit::none();
                let theirs =
                    bare.ray_traverse(Ray32::new_inf(o.into(), d.into()), &mut hit, |r, i| {
                        tris[i].intersect(r)
                    });
                theirs != mesh.closest_hit(r, 0.0, f64::INFINITY).is_some()
            })
            .collect();
        if !disagree.is_empty() {
            let brute_agrees = disagree
                .iter()
                .filter(|r| {
                    let w = WatertightRay::new(r);
                    let brute = (0..n).any(|i| {
                        let [a, b, c] = mesh.triangle(i).map(|v| mesh.points()[v]);
                        w.intersect(a, b, c, 0.0, f64::INFINITY).is_some()
                    });
                    brute == mesh.closest_hit(r, 0.0, f64::INFINITY).is_some()
                })
                .count();
            println!(
                "  {name}: {} ray(s) hit in one of ours and bare obvhs only; the f64 brute-force test agrees with ours on {brute_agrees}",
                disagree.len()
            );
        }
    }
    let per = |bytes: u64| bytes as f64 / n as f64;
    println!(
        "  peak memory while importing and building: {:.0} bytes per triangle ({other_name} {:.0}); held by the built mesh (arrays and BVH): {:.0} bytes per triangle ({other_name} {:.0})",
        per(peak),
        per(other_peak),
        per(mesh.heap_bytes() as u64),
        per(other.heap_bytes() as u64),
    );
}
