//! rt's half of `cargo xtask bench-embree` (the C++ driver `xtask/embree/driver.cpp`
//! is the other): the same rays through the same triangles, timed the same way.
//!
//! - `embree_rays MODEL DIR export`: imports MODEL (degenerate faces skipped) and
//!   writes the triangles the mesh holds and the two ray sets (`common/rays.rs`),
//!   rounded to `f32`, as the driver reads them: `DIR/mesh.bin` (`u32` point and
//!   triangle counts, the points as `f32` x y z, the triangles as `u32` corner
//!   indices) and `DIR/camera.rays`, `DIR/incoherent.rays` (`u32` count, then `f32`
//!   origin and direction per ray). All little-endian.
//! - `embree_rays MODEL DIR trace THREADS`: builds the mesh three times on a pool of
//!   THREADS (the median build time is reported), then traces each set (the rays read
//!   back from DIR, so both tracers see the same bits) in five passes, threads pulling
//!   chunks of 1,024 consecutive rays from an atomic counter, closest hit; prints a
//!   line per set, `set NAME threads T mrays M hits H build_s B bytes_per_tri P` (the
//!   median pass), and writes `DIR/rt-NAME.t`: each ray's hit distance as `f32`
//!   (infinity for a miss), for the agreement check. Then the same in packets of 8
//!   consecutive rays (`Mesh::closest_triangles`), as set `NAME-8` with a last field
//!   `differ_from_single D`, the rays whose distance is not the single ray's to the
//!   bit (`DIR/rt-NAME-8.t`).
//! - `embree_rays MODEL DIR check`: for every ray where rt's and Embree's answers
//!   (`DIR/rt-NAME.t`, `DIR/embree-NAME.t`) differ, by hit or miss or by more than
//!   1e-4 relative in `t`, an `f64` brute force over every triangle (the watertight
//!   test) says which is right; prints `check NAME differ D rt_right R embree_right E`.
#![allow(missing_docs)]

#[path = "common/rays.rs"]
mod rays;
#[path = "common/reference.rs"]
mod reference;

use rt_geom::mesh::PACKET;
use rt_geom::{Mesh, MeshBuilder};
use rt_math::{DVec3, Ray};
use rt_scene::{ImportOptions, load_mesh};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

const CHUNK: usize = 1024;
const PASSES: usize = 5;
const BUILDS: usize = 3;
const SETS: [&str; 2] = ["camera", "incoherent"];

fn put_u32(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}

fn put_f32(out: &mut Vec<u8>, v: f64) {
    out.extend_from_slice(&(v as f32).to_le_bytes());
}

fn export(mesh: &Mesh, dir: &Path) -> std::io::Result<()> {
    let mut bytes = Vec::new();
    put_u32(&mut bytes, mesh.points().len() as u32);
    put_u32(&mut bytes, mesh.triangle_count() as u32);
    for p in mesh.points() {
        p.to_array().iter().for_each(|&v| put_f32(&mut bytes, v));
    }
    for i in 0..mesh.triangle_count() {
        mesh.triangle(i)
            .iter()
            .for_each(|&v| put_u32(&mut bytes, v as u32));
    }
    std::fs::write(dir.join("mesh.bin"), bytes)?;
    for (name, rays) in rays::sets_for(mesh) {
        let mut bytes = Vec::with_capacity(4 + 24 * rays.len());
        put_u32(&mut bytes, rays.len() as u32);
        for ray in &rays {
            for v in ray.origin.to_array().into_iter().chain(ray.dir.to_array()) {
                put_f32(&mut bytes, v);
            }
        }
        std::fs::write(dir.join(format!("{name}.rays")), bytes)?;
    }
    Ok(())
}

fn read_rays(path: &Path) -> Vec<Ray> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let f = |k: usize| f64::from(f32::from_le_bytes(bytes[k..k + 4].try_into().unwrap()));
    let n = u32::from_le_bytes(bytes[0..4].try_into().unwrap()) as usize;
    assert_eq!(bytes.len(), 4 + 24 * n, "{}: wrong size", path.display());
    (0..n)
        .map(|i| {
            let k = 4 + 24 * i;
            Ray::new(
                DVec3::new(f(k), f(k + 4), f(k + 8)),
                DVec3::new(f(k + 12), f(k + 16), f(k + 20)),
            )
        })
        .collect()
}

/// One pass over `rays` on `threads` threads pulling chunks from a counter; the hit
/// distances go into `t`.
fn pass(mesh: &Mesh, rays: &[Ray], threads: usize, packets: bool, t: &mut [f32]) -> f64 {
    let next = AtomicUsize::new(0);
    let chunks: Vec<std::sync::Mutex<&mut [f32]>> =
        t.chunks_mut(CHUNK).map(std::sync::Mutex::new).collect();
    let start = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(chunk) = chunks.get(k) else { break };
                    let mut out = chunk.lock().unwrap();
                    let rays = &rays[k * CHUNK..(k * CHUNK + out.len())];
                    if packets {
                        // The hit records too, as for single rays below.
                        let mut found = [None; PACKET];
                        for (slots, rays) in out.chunks_mut(PACKET).zip(rays.chunks(PACKET)) {
                            let found = &mut found[..rays.len()];
                            mesh.closest_triangles(rays, 0.0, f64::INFINITY, found);
                            for ((slot, ray), hit) in slots.iter_mut().zip(rays).zip(&*found) {
                                *slot = hit
                                    .map_or(f32::INFINITY, |h| mesh.hit_record(ray, &h).t as f32);
                            }
                        }
                    } else {
                        for (slot, ray) in out.iter_mut().zip(rays) {
                            *slot = mesh
                                .closest_hit(ray, 0.0, f64::INFINITY)
                                .map_or(f32::INFINITY, |h| h.t as f32);
                        }
                    }
                }
            });
        }
    });
    start.elapsed().as_secs_f64()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: embree_rays MODEL DIR export | embree_rays MODEL DIR trace THREADS | embree_rays MODEL DIR check";
    let (model, dir, mode) = match &args[..] {
        [_, m, d, mode, ..] => (m, PathBuf::from(d), mode.as_str()),
        _ => panic!("{usage}"),
    };
    let options = ImportOptions::default().with_skip_degenerate_faces(true);
    let mesh = load_mesh(Path::new(model), &options)
        .unwrap_or_else(|e| panic!("{}", e.one_line()))
        .mesh;
    match mode {
        "export" => export(&mesh, &dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())),
        "trace" => {
            let threads: usize = args.get(4).and_then(|t| t.parse().ok()).expect(usage);
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut builds = Vec::new();
            let mut built = None;
            for _ in 0..BUILDS {
                let mut b = MeshBuilder::new();
                for (i, p) in mesh.points().iter().enumerate() {
                    b.add_point(i, *p).unwrap();
                }
                for i in 0..mesh.triangle_count() {
                    b.add_triangle(mesh.triangle(i)).unwrap();
                }
                let start = Instant::now();
                let m = pool.install(|| b.build().unwrap());
                builds.push(start.elapsed().as_secs_f64());
                built = Some(m);
            }
            let mesh = built.expect("built above");
            let per_tri = mesh.heap_bytes() as f64 / mesh.triangle_count() as f64;
            let build = median(builds);
            for name in SETS {
                let rays = read_rays(&dir.join(format!("{name}.rays")));
                let mut single = Vec::new();
                for packets in [false, true] {
                    let mut t = vec![0f32; rays.len()];
                    let times: Vec<f64> = (0..PASSES)
                        .map(|_| pass(&mesh, &rays, threads, packets, &mut t))
                        .collect();
                    let hits = t.iter().filter(|t| t.is_finite()).count();
                    let mrays = rays.len() as f64 / median(times) / 1e6;
                    let (set, extra) = if packets {
                        let differ = t
                            .iter()
                            .zip(&single)
                            .filter(|(a, b): &(&f32, &f32)| a.to_bits() != b.to_bits())
                            .count();
                        (format!("{name}-8"), format!(" differ_from_single {differ}"))
                    } else {
                        (name.to_string(), String::new())
                    };
                    println!(
                        "set {set} threads {threads} mrays {mrays:.3} hits {hits} build_s {build:.4} bytes_per_tri {per_tri:.1}{extra}"
                    );
                    let bytes: Vec<u8> = t.iter().flat_map(|v| v.to_le_bytes()).collect();
                    let path = dir.join(format!("rt-{set}.t"));
                    std::fs::write(&path, bytes)
                        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                    single = t;
                }
            }
        }
        "check" => check(&mesh, &dir),
        _ => panic!("{usage}"),
    }
}

fn check(mesh: &Mesh, dir: &Path) {
    let read_t = |name: String| -> Vec<f32> {
        let path = dir.join(name);
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        bytes
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect()
    };
    for name in SETS {
        let rays = read_rays(&dir.join(format!("{name}.rays")));
        let ours = read_t(format!("rt-{name}.t"));
        let theirs = read_t(format!("embree-{name}.t"));
        let same = |x: f32, y: f32| {
            x.is_finite() == y.is_finite()
                && (!x.is_finite() || (x - y).abs() <= 1e-4 * x.abs().max(1.0))
        };
        let differ: Vec<usize> = (0..rays.len())
            .filter(|&i| !same(ours[i], theirs[i]))
            .collect();
        let (mut rt_right, mut embree_right) = (0, 0);
        for &i in &differ {
            let truth = reference::brute_force(mesh, &rays[i]).map_or(f32::INFINITY, |t| t as f32);
            rt_right += usize::from(same(ours[i], truth));
            embree_right += usize::from(same(theirs[i], truth));
        }
        println!(
            "check {name} differ {} rt_right {rt_right} embree_right {embree_right}",
            differ.len()
        );
    }
}
