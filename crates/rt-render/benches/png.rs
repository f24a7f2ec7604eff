//! Cost of writing a PNG (tone map, filters, compression, in memory) at each
//! compression level, on 1 and 2 threads, for a film like a small render's: a
//! 400 x 400 image that is mostly flat background with a shaded disc, and a 1280 x
//! 720 one of smooth gradients with noisy rows. Measures only; asserts nothing.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rt_optics::{Film, ToneMap};
use rt_render::{PngCompression, png_bytes};
use std::hint::black_box;

/// A dark background with a lit disc, as the `sphere` demo renders.
fn disc(size: u32) -> Film {
    let mut film = Film::new(size, size);
    let c = size as f32 / 2.0;
    for (i, p) in film.pixels_mut().iter_mut().enumerate() {
        let (x, y) = ((i as u32 % size) as f32 - c, (i as u32 / size) as f32 - c);
        let r2 = (x * x + y * y) / (0.3 * c * c);
        *p = if r2 < 1.0 {
            let shade = (1.0 - r2).sqrt() * (0.5 + 0.5 * (x - y) / c);
            [0.6 * shade, 0.2 * shade, 0.2 * shade]
        } else {
            [0.0; 3]
        };
    }
    film
}

#[path = "../tests/common/films.rs"]
mod films;

fn png(c: &mut Criterion) {
    let mut group = c.benchmark_group("png");
    let tonemap = ToneMap::Srgb { exposure: 0.0 };
    for (name, film) in [
        ("dot-1", disc(1)),
        ("disc-400", disc(400)),
        ("gradients-1280x720", films::gradients(1280, 720)),
    ] {
        group.throughput(Throughput::Elements(u64::from(
            film.width() * film.height(),
        )));
        for (level, compression) in [
            ("fast", PngCompression::Fast),
            ("balanced", PngCompression::Balanced),
            ("high", PngCompression::High),
        ] {
            for threads in [1, 2] {
                group.bench_function(format!("{name}/{level}/{threads}t"), |b| {
                    b.iter(|| {
                        png_bytes(black_box(&film), &tonemap, compression, threads)
                            .map(|bytes| bytes.len())
                    })
                });
            }
        }
    }
    group.finish();
}

criterion_group!(benches, png);
criterion_main!(benches);
