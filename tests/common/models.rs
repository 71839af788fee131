//! One mesh written in every format gouraud reads (OBJ, PLY ascii / binary LE / BE, STL ascii /
//! binary, glTF with an embedded or external buffer, GLB), by writers of the tests' own from
//! the formats' specs, so that the readers are checked against files they did not make.
#![allow(dead_code)]

use base64::Engine as _;
use glam::DVec3;
use serde_json::json;

/// Files to write: name and bytes.
pub type Files = Vec<(String, Vec<u8>)>;

/// Polygons over shared vertices, with optional per-vertex normals and colours.
#[derive(Clone, Debug)]
pub struct Model {
    pub positions: Vec<[f32; 3]>,
    pub normals: Option<Vec<[f32; 3]>>,
    /// Each channel k / 255, so that PLY's uchar colours hold them exactly.
    pub colors: Option<Vec<[u8; 3]>>,
    /// Counter-clockwise from outside; 3 or more corners.
    pub faces: Vec<Vec<u32>>,
}

impl Model {
    /// A sphere of radius 1 in `stacks` bands: triangles at the poles, quads between, so
    /// that polygons are fanned too.
    pub fn sphere(stacks: usize, slices: usize) -> Model {
        let mut positions = vec![[0.0f32, 1.0, 0.0]];
        for i in 1..stacks {
            let theta = std::f64::consts::PI * i as f64 / stacks as f64;
            for j in 0..slices {
                let phi = 2.0 * std::f64::consts::PI * j as f64 / slices as f64;
                positions.push([
                    (theta.sin() * phi.cos()) as f32,
                    theta.cos() as f32,
                    (-theta.sin() * phi.sin()) as f32,
                ]);
            }
        }
        positions.push([0.0, -1.0, 0.0]);
        let bottom = positions.len() as u32 - 1;
        let ring = |i: usize, j: usize| (1 + (i - 1) * slices + j % slices) as u32;
        let mut faces = Vec::new();
        for j in 0..slices {
            faces.push(vec![0, ring(1, j), ring(1, j + 1)]);
        }
        for i in 1..stacks - 1 {
            for j in 0..slices {
                faces.push(vec![
                    ring(i, j),
                    ring(i + 1, j),
                    ring(i + 1, j + 1),
                    ring(i, j + 1),
                ]);
            }
        }
        for j in 0..slices {
            faces.push(vec![ring(stacks - 1, j), bottom, ring(stacks - 1, j + 1)]);
        }
        let normals = positions.clone();
        Model {
            positions,
            normals: Some(normals),
            colors: None,
            faces,
        }
    }

    pub fn with_colors(mut self) -> Model {
        let n = self.positions.len();
        self.colors = Some(
            (0..n)
                .map(|i| {
                    [
                        (i * 37 % 256) as u8,
                        (255 - i * 11 % 256) as u8,
                        (i * 5 % 256) as u8,
                    ]
                })
                .collect(),
        );
        self
    }

    pub fn without_normals(mut self) -> Model {
        self.normals = None;
        self
    }

    pub fn color(&self, v: usize) -> Option<[f32; 3]> {
        self.colors.as_ref().map(|c| c[v].map(|k| k as f32 / 255.0))
    }

    /// Triangles fanned from each face's first corner, as the readers fan polygons.
    pub fn triangles(&self) -> Vec<[u32; 3]> {
        let mut out = Vec::new();
        for f in &self.faces {
            for k in 2..f.len() {
                out.push([f[0], f[k - 1], f[k]]);
            }
        }
        out
    }

    pub fn obj(&self) -> String {
        let mut s = String::from("# written by the tests\n");
        for (i, p) in self.positions.iter().enumerate() {
            s += &format!("v {} {} {}", p[0], p[1], p[2]);
            if let Some(c) = self.color(i) {
                s += &format!(" {} {} {}", c[0], c[1], c[2]);
            }
            s += "\n";
        }
        for n in self.normals.iter().flatten() {
            s += &format!("vn {} {} {}\n", n[0], n[1], n[2]);
        }
        for f in &self.faces {
            s += "f";
            for &v in f {
                match self.normals {
                    Some(_) => s += &format!(" {}//{}", v + 1, v + 1),
                    None => s += &format!(" {}", v + 1),
                }
            }
            s += "\n";
        }
        s
    }

    /// `encoding`: "ascii", "binary_little_endian" or "binary_big_endian".
    pub fn ply(&self, encoding: &str) -> Vec<u8> {
        let mut h = format!(
            "ply\nformat {encoding} 1.0\ncomment written by the tests\nelement vertex {}\n\
             property float x\nproperty float y\nproperty float z\n",
            self.positions.len()
        );
        if self.normals.is_some() {
            h += "property float nx\nproperty float ny\nproperty float nz\n";
        }
        if self.colors.is_some() {
            h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
        }
        h += &format!(
            "element face {}\nproperty list uchar int vertex_indices\nend_header\n",
            self.faces.len()
        );
        let mut out = h.into_bytes();
        let big = encoding == "binary_big_endian";
        let f32_bytes = |x: f32| {
            if big {
                x.to_be_bytes()
            } else {
                x.to_le_bytes()
            }
        };
        for (i, p) in self.positions.iter().enumerate() {
            let mut floats: Vec<f32> = p.to_vec();
            if let Some(n) = &self.normals {
                floats.extend(n[i]);
            }
            let rgb = self.colors.as_ref().map(|c| c[i]);
            if encoding == "ascii" {
                let mut line: Vec<String> = floats.iter().map(|x| x.to_string()).collect();
                line.extend(rgb.iter().flatten().map(|k| k.to_string()));
                out.extend(format!("{}\n", line.join(" ")).bytes());
            } else {
                for x in floats {
                    out.extend(f32_bytes(x));
                }
                out.extend(rgb.iter().flatten());
            }
        }
        for f in &self.faces {
            if encoding == "ascii" {
                let corners: Vec<String> = f.iter().map(|v| v.to_string()).collect();
                out.extend(format!("{} {}\n", f.len(), corners.join(" ")).bytes());
            } else {
                out.push(f.len() as u8);
                for &v in f {
                    let v = v as i32;
                    out.extend(if big {
                        v.to_be_bytes()
                    } else {
                        v.to_le_bytes()
                    });
                }
            }
        }
        out
    }

    /// Each triangle's facet normal: normalize(cross(b - a, c - a)) in f64, as f32.
    fn facets(&self) -> Vec<([f32; 3], [[f32; 3]; 3])> {
        self.triangles()
            .iter()
            .map(|t| {
                let p = t.map(|v| self.positions[v as usize]);
                let d = |v: [f32; 3]| DVec3::from(v.map(f64::from));
                let n = (d(p[1]) - d(p[0])).cross(d(p[2]) - d(p[0])).normalize();
                (n.as_vec3().to_array(), p)
            })
            .collect()
    }

    pub fn stl_ascii(&self) -> Vec<u8> {
        let mut s = String::from("solid tests\n");
        for (n, p) in self.facets() {
            s += &format!(
                "  facet normal {} {} {}\n    outer loop\n",
                n[0], n[1], n[2]
            );
            for v in p {
                s += &format!("      vertex {} {} {}\n", v[0], v[1], v[2]);
            }
            s += "    endloop\n  endfacet\n";
        }
        s += "endsolid tests\n";
        s.into_bytes()
    }

    pub fn stl_binary(&self) -> Vec<u8> {
        // A header that starts with "solid", as many exporters write it.
        let mut out = b"solid binary, written by the tests".to_vec();
        out.resize(80, b' ');
        let facets = self.facets();
        out.extend((facets.len() as u32).to_le_bytes());
        for (n, p) in facets {
            for x in n.iter().chain(p.iter().flatten()) {
                out.extend(x.to_le_bytes());
            }
            out.extend([0u8; 2]);
        }
        out
    }

    /// The glTF document (JSON) and its one buffer: positions, [normals], [colours (f32
    /// RGB)], u32 indices. `buffer_uri`: None for a GLB's BIN chunk, Some("data:...") or a
    /// file name. With colours, a white dielectric material, so that kd = the colours.
    fn gltf_parts(&self, buffer_uri: Option<String>) -> (serde_json::Value, Vec<u8>) {
        let mut bin = Vec::new();
        let mut views = Vec::new();
        let mut accessors = Vec::new();
        let mut attributes = serde_json::Map::new();
        let mut add = |bin: &mut Vec<u8>, data: Vec<u8>, accessor: serde_json::Value| {
            views.push(json!({ "buffer": 0, "byteOffset": bin.len(), "byteLength": data.len() }));
            bin.extend(data);
            let mut a = accessor;
            a["bufferView"] = json!(views.len() - 1);
            accessors.push(a);
            accessors.len() - 1
        };
        let floats = |v: &[[f32; 3]]| -> Vec<u8> {
            v.iter().flatten().flat_map(|x| x.to_le_bytes()).collect()
        };
        let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let n = self.positions.len();
        let a = add(
            &mut bin,
            floats(&self.positions),
            json!({ "componentType": 5126, "count": n, "type": "VEC3", "min": lo, "max": hi }),
        );
        attributes.insert("POSITION".into(), json!(a));
        if let Some(normals) = &self.normals {
            let a = add(
                &mut bin,
                floats(normals),
                json!({ "componentType": 5126, "count": n, "type": "VEC3" }),
            );
            attributes.insert("NORMAL".into(), json!(a));
        }
        if self.colors.is_some() {
            let c: Vec<[f32; 3]> = (0..n).map(|v| self.color(v).unwrap()).collect();
            let a = add(
                &mut bin,
                floats(&c),
                json!({ "componentType": 5126, "count": n, "type": "VEC3" }),
            );
            attributes.insert("COLOR_0".into(), json!(a));
        }
        let indices: Vec<u8> = self
            .triangles()
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let count = indices.len() / 4;
        let a = add(
            &mut bin,
            indices,
            json!({ "componentType": 5125, "count": count, "type": "SCALAR" }),
        );
        let mut primitive = json!({ "attributes": attributes, "indices": a });
        let mut doc = json!({
            "asset": { "version": "2.0", "generator": "the gouraud tests" },
            "scene": 0,
            "scenes": [{ "nodes": [0] }],
            "nodes": [{ "mesh": 0 }],
            "bufferViews": views,
            "accessors": accessors,
        });
        if self.colors.is_some() {
            primitive["material"] = json!(0);
            doc["materials"] = json!([{ "pbrMetallicRoughness": {
                "baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0
            }}]);
        }
        doc["meshes"] = json!([{ "primitives": [primitive] }]);
        let mut buffer = json!({ "byteLength": bin.len() });
        if let Some(uri) = buffer_uri {
            buffer["uri"] = json!(uri);
        }
        doc["buffers"] = json!([buffer]);
        (doc, bin)
    }

    /// A .gltf with its buffer embedded as a data: URI.
    pub fn gltf_embedded(&self) -> Vec<u8> {
        let (_, bin) = self.gltf_parts(None);
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&bin)
        );
        serde_json::to_vec_pretty(&self.gltf_parts(Some(uri)).0).unwrap()
    }

    /// A .gltf naming its buffer `buffer_file` (to be written beside it), and the buffer.
    pub fn gltf_external(&self, buffer_file: &str) -> (Vec<u8>, Vec<u8>) {
        let (doc, bin) = self.gltf_parts(Some(buffer_file.replace(' ', "%20")));
        (serde_json::to_vec(&doc).unwrap(), bin)
    }

    pub fn glb(&self) -> Vec<u8> {
        let (doc, mut bin) = self.gltf_parts(None);
        let mut json = serde_json::to_vec(&doc).unwrap();
        while !json.len().is_multiple_of(4) {
            json.push(b' ');
        }
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let total = 12 + 8 + json.len() + 8 + bin.len();
        let mut out = b"glTF".to_vec();
        out.extend(2u32.to_le_bytes());
        out.extend((total as u32).to_le_bytes());
        out.extend((json.len() as u32).to_le_bytes());
        out.extend(b"JSON");
        out.extend(json);
        out.extend((bin.len() as u32).to_le_bytes());
        out.extend(b"BIN\0");
        out.extend(bin);
        out
    }

    /// Every format, as (file name, files to write: name and bytes).
    pub fn all_formats(&self) -> Vec<(String, Files)> {
        let one = |name: &str, bytes: Vec<u8>| (name.to_string(), vec![(name.to_string(), bytes)]);
        let (gltf, bin) = self.gltf_external("the buffer.bin");
        vec![
            one("m.obj", self.obj().into_bytes()),
            one("ascii.ply", self.ply("ascii")),
            one("le.ply", self.ply("binary_little_endian")),
            one("be.ply", self.ply("binary_big_endian")),
            one("ascii.stl", self.stl_ascii()),
            one("binary.stl", self.stl_binary()),
            one("embedded.gltf", self.gltf_embedded()),
            (
                "external.gltf".to_string(),
                vec![
                    ("external.gltf".to_string(), gltf),
                    ("the buffer.bin".to_string(), bin),
                ],
            ),
            one("m.glb", self.glb()),
        ]
    }
}
