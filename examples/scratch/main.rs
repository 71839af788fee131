use glam::{DMat4, DVec3};
use gouraud::lighting::{EyeLight, Plan};
use gouraud::mesh::{MaterialGroup, Mesh};
use gouraud::render::{PreparedObject, PreparedScene, render_prepared, check_validation};
use gouraud::scene::{Material, Terms};
use gouraud::shaders::{LightLoop, VertexVariant};
use gouraud::vk::{Gpu, GpuOptions};
use gouraud::lighting::transform::*;

fn main() {
    let flat = std::env::args().any(|a| a == "flat");
    let lit = std::env::args().any(|a| a == "lit");
    let no_ext = std::env::args().any(|a| a == "noext");
    let mesh = Mesh {
        positions: vec![[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]],
        normals: if lit { Some(vec![[0.0, 0.0, 1.0]; 3]) } else { None },
        indices: vec![0, 1, 2],
        groups: vec![MaterialGroup { first_index: 0, index_count: 3, material: Material { ka: DVec3::new(1.0, 0.5, 0.25), kd: DVec3::splat(0.5), ks: DVec3::ZERO, shininess: 0.0 } }],
    };
    let view = look_at(DVec3::new(0.0, 0.0, 3.0), DVec3::ZERO, DVec3::Y);
    let proj = gl_to_vulkan_clip() * perspective(60.0, 1.0, 0.1, 100.0);
    let variant = VertexVariant { ambient: true, diffuse: lit, specular: false, lights: LightLoop::Baked(if lit {1} else {0}), flat };
    let prepared = PreparedScene {
        plan: Plan { requested: Terms::ALL, used: Terms { ambient: true, diffuse: lit, specular: false }, lights: if lit { vec![0] } else { vec![] }, variant, normals: None, left_out: vec![] },
        objects: vec![PreparedObject { mesh, model_view: view * DMat4::IDENTITY, normal_matrix: Some(glam::DMat3::IDENTITY), mirrored: false }],
        projection: proj,
        lights: if lit { vec![EyeLight { position: DVec3::new(0.0, 0.0, 0.0), color: DVec3::ONE }] } else { vec![] },
        ambient: DVec3::splat(0.5),
        width: 64, height: 64, background: DVec3::new(0.0, 0.0, 0.2), cull_back: true, name: "scratch".into(),
    };
    let gpu = Gpu::new(&GpuOptions { validate: true, no_provoking_vertex_ext: no_ext, ..Default::default() }).unwrap();
    let img = render_prepared(&gpu, &prepared).unwrap();
    check_validation(&gpu).unwrap();
    println!("centre {:?} corner {:?} top-centre {:?}", img.pixel(32, 40), img.pixel(0, 0), img.pixel(32, 20));
    gouraud::output::write_png(&img, std::path::Path::new("/tmp/scratch.png")).unwrap();
}
