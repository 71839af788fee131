//! The CPU parts of getting a frame out: OBJ loading, normal generation, cluster (vertex-cache)
//! order and PNG encoding. `cargo bench --bench cpu`; the GPU side is `gouraud bench SCENE`.
//! `GOURAUD_BENCH_OBJ=FILE` adds the loading of that file, any model format by its extension
//! (docs/performance.md: the benchmark sphere of 1M triangles as OBJ, PLY, GLB, STL); with `GOURAUD_BENCH_OBJ_LOADS=N` as well, the bench only loads it
//! N times and prints each load's wall time, for interleaved A/B runs of two builds.

use std::fmt::Write as _;
use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{Criterion, criterion_group};
use gouraud::mesh::cache_order::{cluster_mesh, draw_module_invocations};
use gouraud::mesh::{NormalOptions, finish_mesh, load_raw};
use gouraud::render::RgbImage;
use gouraud::scene::{Geometry, MaterialOverride, NormalSource};

/// A UV sphere as an OBJ file with `v`, `vn` and `f v//vn` lines, as exporters write them.
fn sphere_obj(stacks: usize, slices: usize, header: &str) -> String {
    let mut text = String::from(header);
    let vertex = |x: f64, y: f64, z: f64, text: &mut String| {
        writeln!(text, "v {x:.9} {y:.9} {z:.9}\nvn {x:.9} {y:.9} {z:.9}").unwrap();
    };
    vertex(0.0, 1.0, 0.0, &mut text);
    for i in 1..stacks {
        let phi = std::f64::consts::PI * i as f64 / stacks as f64;
        for j in 0..slices {
            let theta = 2.0 * std::f64::consts::PI * j as f64 / slices as f64;
            vertex(
                phi.sin() * theta.cos(),
                phi.cos(),
                -phi.sin() * theta.sin(),
                &mut text,
            );
        }
    }
    vertex(0.0, -1.0, 0.0, &mut text);
    let ring = |r: usize, j: usize| 2 + r * slices + j % slices;
    let south = 2 + (stacks - 1) * slices;
    for j in 0..slices {
        let (a, b) = (ring(0, j), ring(0, j + 1));
        writeln!(text, "f 1//1 {a}//{a} {b}//{b}").unwrap();
    }
    for r in 0..stacks - 2 {
        for j in 0..slices {
            let (a, b, c, d) = (
                ring(r, j),
                ring(r + 1, j),
                ring(r + 1, j + 1),
                ring(r, j + 1),
            );
            writeln!(
                text,
                "f {a}//{a} {b}//{b} {c}//{c}\nf {a}//{a} {c}//{c} {d}//{d}"
            )
            .unwrap();
        }
    }
    for j in 0..slices {
        let (a, b) = (ring(stacks - 2, j), ring(stacks - 2, j + 1));
        writeln!(text, "f {a}//{a} {south}//{south} {b}//{b}").unwrap();
    }
    text
}

struct Files {
    dir: PathBuf,
}

impl Files {
    fn new() -> Files {
        let dir = std::env::temp_dir().join(format!("gouraud-bench-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        Files { dir }
    }
    fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }
}

impl Drop for Files {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn load(path: &Path) -> gouraud::mesh::RawMesh {
    load_raw(
        &Geometry::Mesh(path.to_path_buf()),
        &MaterialOverride::default(),
    )
    .unwrap()
}

fn file_normals() -> Option<NormalOptions> {
    Some(NormalOptions {
        source: NormalSource::File,
        crease_angle_deg: 180.0,
    })
}

fn obj_load(c: &mut Criterion) {
    let files = Files::new();
    // 200 x 300: 119,400 triangles, about 10 MB of text.
    let plain = files.write("plain.obj", &sphere_obj(200, 300, ""));
    // The same mesh as an exporter writes it: a comment, an object, a smoothing group and a
    // material (none defined: the default).
    let header = "# exported\no sphere\ns 1\nusemtl none\n";
    let exported = files.write("exported.obj", &sphere_obj(200, 300, header));
    assert_eq!(load(&plain).triangles, load(&exported).triangles);
    let mut g = c.benchmark_group("obj_load_120k_triangles");
    g.sample_size(10);
    g.bench_function("plain", |b| b.iter(|| black_box(load(&plain))));
    g.bench_function("exported", |b| b.iter(|| black_box(load(&exported))));
    g.finish();
    if let Some(path) = std::env::var_os("GOURAUD_BENCH_OBJ") {
        let path = PathBuf::from(path);
        let mut g = c.benchmark_group("obj_load_file");
        g.sample_size(10);
        g.bench_function("load_raw", |b| b.iter(|| black_box(load(&path))));
        g.finish();
    }
}

fn normals(c: &mut Criterion) {
    let raw = load_raw(
        &Geometry::Sphere {
            stacks: 200,
            slices: 300,
        },
        &MaterialOverride::default(),
    )
    .unwrap();
    let mut g = c.benchmark_group("normals_120k_triangles");
    g.sample_size(10);
    for (name, source, crease) in [
        ("vertex_smooth", NormalSource::Vertex, 180.0),
        ("vertex_crease_60", NormalSource::Vertex, 60.0),
        ("face", NormalSource::Face, 180.0),
        ("file", NormalSource::File, 180.0),
    ] {
        let options = Some(NormalOptions {
            source,
            crease_angle_deg: crease,
        });
        g.bench_function(name, |b| {
            b.iter(|| black_box(finish_mesh(raw.clone(), options).unwrap()))
        });
    }
    g.finish();
}

fn cache_order(c: &mut Criterion) {
    let raw = load_raw(
        &Geometry::Sphere {
            stacks: 200,
            slices: 300,
        },
        &MaterialOverride::default(),
    )
    .unwrap();
    let mesh = finish_mesh(raw, file_normals()).unwrap();
    let (clustered, _) = cluster_mesh(mesh.clone());
    println!(
        "draw-module vertex shader invocations for {} triangles: {} in file order, {} in \
         cluster order",
        mesh.triangle_count(),
        draw_module_invocations(&mesh.indices),
        draw_module_invocations(&clustered.indices)
    );
    let mut g = c.benchmark_group("cache_order_120k_triangles");
    g.sample_size(10);
    g.bench_function("cluster_mesh", |b| {
        b.iter_batched(
            || mesh.clone(),
            |mesh| black_box(cluster_mesh(mesh)),
            criterion::BatchSize::LargeInput,
        )
    });
    g.finish();
}

/// One mesh as binary PLY (x y z and faces, no normals: a scan's), binary STL and OBJ (`v`, `f`).
fn mesh_files(raw: &gouraud::mesh::RawMesh, files: &Files) -> [PathBuf; 3] {
    let mut ply = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\n\
         property float y\nproperty float z\nelement face {}\n\
         property list uchar int vertex_indices\nend_header\n",
        raw.positions.len(),
        raw.triangles.len()
    )
    .into_bytes();
    for p in &raw.positions {
        ply.extend(p.iter().flat_map(|c| c.to_le_bytes()));
    }
    for t in &raw.triangles {
        ply.push(3);
        ply.extend(t.iter().flat_map(|&v| (v as i32).to_le_bytes()));
    }
    let mut stl = vec![0u8; 80];
    stl.extend((raw.triangles.len() as u32).to_le_bytes());
    for t in &raw.triangles {
        let [a, b, c] = t.map(|v| glam::Vec3::from_array(raw.positions[v as usize]));
        let n = (b - a).cross(c - a).normalize_or_zero();
        for v in [n, a, b, c] {
            stl.extend(v.to_array().iter().flat_map(|c| c.to_le_bytes()));
        }
        stl.extend([0, 0]);
    }
    let mut obj = String::new();
    for p in &raw.positions {
        writeln!(obj, "v {} {} {}", p[0], p[1], p[2]).unwrap();
    }
    for t in &raw.triangles {
        writeln!(obj, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1).unwrap();
    }
    let bytes = |name: &str, b: &[u8]| {
        let path = files.dir.join(name);
        std::fs::write(&path, b).unwrap();
        path
    };
    [
        bytes("m.ply", &ply),
        bytes("m.stl", &stl),
        files.write("m.obj", &obj),
    ]
}

/// The same mesh from each format (issue 26): a bare model's load (read, normals, index) of
/// binary PLY against binary STL, and the frame's vertex work (the draw module's vertex
/// shader invocations in cluster order, with vertex normals: the same counts from every
/// format) printed per format.
fn formats(c: &mut Criterion) {
    let raw = load_raw(
        &Geometry::Sphere {
            stacks: 200,
            slices: 300,
        },
        &MaterialOverride::default(),
    )
    .unwrap();
    let files = Files::new();
    let [ply, stl, obj] = mesh_files(&raw, &files);
    let vertex = Some(NormalOptions {
        source: NormalSource::Vertex,
        crease_angle_deg: 180.0,
    });
    for path in [&obj, &ply, &stl] {
        let (clustered, _) = cluster_mesh(finish_mesh(load(path), vertex).unwrap());
        println!(
            "{}: {} vertices, {} draw-module vertex shader invocations in cluster order",
            path.file_name().unwrap().to_string_lossy(),
            clustered.positions.len(),
            draw_module_invocations(&clustered.indices)
        );
    }
    let mut g = c.benchmark_group("bare_model_load_120k_triangles");
    g.sample_size(10);
    for (name, path) in [("ply_binary", &ply), ("stl_binary", &stl)] {
        g.bench_function(name, |b| {
            b.iter(|| black_box(finish_mesh(load(path), file_normals()).unwrap()))
        });
    }
    g.finish();
}

fn png_encode(c: &mut Criterion) {
    let (width, height) = (1920u32, 1080u32);
    // A shaded disc on a flat background, like a rendered frame.
    let mut pixels = Vec::with_capacity((width * height * 3) as usize);
    for y in 0..height {
        for x in 0..width {
            let (dx, dy) = (x as f64 - 960.0, y as f64 - 540.0);
            let r = (dx * dx + dy * dy).sqrt() / 480.0;
            let v = if r < 1.0 {
                (255.0 * (1.0 - r * r)) as u8
            } else {
                13
            };
            pixels.extend_from_slice(&[v, v / 2, 13]);
        }
    }
    let image = RgbImage::from_raw(width, height, pixels).expect("3 bytes per pixel");
    let mut g = c.benchmark_group("png_encode");
    g.sample_size(10);
    g.bench_function("rgb8_1920x1080", |b| {
        b.iter(|| {
            let mut out = Vec::with_capacity(1 << 20);
            gouraud::output::encode_png(&image, &mut out).unwrap();
            black_box(out)
        })
    });
    g.finish();
}

criterion_group!(cpu, obj_load, normals, cache_order, formats, png_encode);

fn main() {
    let file = std::env::var_os("GOURAUD_BENCH_OBJ");
    let loads = std::env::var("GOURAUD_BENCH_OBJ_LOADS").ok();
    if let (Some(file), Some(loads)) = (file, loads) {
        let path = PathBuf::from(file);
        for _ in 0..loads
            .parse::<usize>()
            .expect("GOURAUD_BENCH_OBJ_LOADS: a count")
        {
            let start = std::time::Instant::now();
            let raw = black_box(load(&path));
            let took = start.elapsed();
            drop(raw);
            println!("load_raw {:.1} ms", took.as_secs_f64() * 1e3);
        }
        return;
    }
    cpu();
    Criterion::default().configure_from_args().final_summary();
}
