//! The reader on generated files: each file is written here with the mesh it must give worked
//! out as it is written (vertices copied per model in first-use order, faces fanned from their
//! first corner, materials, smoothing groups, colours), and loaded cut into chunks and pieces
//! of many sizes; errors put at a known line are reported at that line.

use std::collections::HashMap;
use std::fmt::Write as _;

use super::tests::TempDir;
use super::*;

/// SplitMix64: deterministic, so a failure reproduces.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn chance(&mut self, percent: usize) -> bool {
        self.below(100) < percent
    }
}

/// The mesh a generated file must give.
#[derive(Debug, Default, PartialEq)]
struct Expected {
    positions: Vec<[u32; 3]>,
    triangles: Vec<[u32; 3]>,
    corner_normals: Vec<[u32; 3]>,
    triangle_materials: Vec<u32>,
    materials: usize,
    smoothing_groups: Option<Vec<u32>>,
    vertex_colors: Option<Vec<[u32; 3]>>,
}

fn bits(v: [f32; 3]) -> [u32; 3] {
    v.map(f32::to_bits)
}

const NAN3: [f32; 3] = [f32::NAN; 3];

/// The library every generated OBJ names: two materials.
const LIBRARY: &str = "newmtl m0\nKd 1 0 0\nnewmtl m1\nKd 0 0 1\n";

/// Writes an OBJ file statement by statement, working out the mesh it means.
struct Writer {
    rng: Rng,
    text: String,
    /// Line breaks written.
    lines: usize,
    positions: Vec<[f32; 3]>,
    colors: Vec<Option<[f32; 3]>>,
    normals: Vec<[f32; 3]>,
    texcoords: usize,
    // The model being written: file vertex -> its index in the mesh.
    model: HashMap<usize, u32>,
    faces_in_model: usize,
    material: Option<u32>,
    group: u32,
    any_smoothing: bool,
    mesh_positions: Vec<[f32; 3]>,
    mesh_colors: Vec<Option<[f32; 3]>>,
    expected: Expected,
    corner_normals: Vec<[f32; 3]>,
}

impl Writer {
    fn new(seed: u64) -> Writer {
        let mut w = Writer {
            rng: Rng(seed),
            text: String::new(),
            lines: 0,
            positions: Vec::new(),
            colors: Vec::new(),
            normals: Vec::new(),
            texcoords: 0,
            model: HashMap::new(),
            faces_in_model: 0,
            material: None,
            group: 0,
            any_smoothing: false,
            mesh_positions: Vec::new(),
            mesh_colors: Vec::new(),
            expected: Expected::default(),
            corner_normals: Vec::new(),
        };
        w.statement(&["mtllib".into(), "lib.mtl".into()]);
        w
    }

    /// A number as some exporter might write it; the standard parser reads it back exactly.
    fn number(&mut self, x: f32) -> String {
        let text = match self.rng.below(5) {
            0 => format!("{x:e}"),
            1 => format!("{x:.9e}"),
            2 if x >= 0.0 => format!("+{x}"),
            3 => format!("{x:E}"),
            _ => format!("{x}"),
        };
        assert_eq!(
            text.parse::<f32>().map(f32::to_bits),
            Ok(x.to_bits()),
            "{text}"
        );
        text
    }

    fn coordinate(&mut self) -> f32 {
        let magnitude = [1.0, 1e-3, 1e3, 1e-20, 1e20][self.rng.below(5)];
        let unit = (self.rng.next() >> 40) as f64 / (1u64 << 24) as f64 - 0.5;
        (unit * magnitude) as f32
    }

    /// Writes one statement: words separated by spaces or tabs, sometimes continued onto the
    /// next line or followed by a comment, ending in LF or CRLF.
    fn statement(&mut self, words: &[String]) -> usize {
        let line = self.lines + 1;
        if self.rng.chance(10) {
            self.text.push_str(["  ", "\t", " \t "][self.rng.below(3)]);
        }
        for (i, word) in words.iter().enumerate() {
            if i > 0 {
                let separator = match self.rng.below(20) {
                    0 => " \\\n",
                    1 => "\t\\\r\n  ",
                    2 => "\t",
                    3 => "  ",
                    _ => " ",
                };
                self.lines += separator.matches('\n').count();
                self.text.push_str(separator);
            }
            self.text.push_str(word);
        }
        if self.rng.chance(10) {
            self.text
                .push_str([" # note", "\t#", " #x \\"][self.rng.below(3)]);
        }
        self.text
            .push_str(if self.rng.chance(20) { "\r\n" } else { "\n" });
        self.lines += 1;
        line
    }

    fn filler(&mut self) {
        let text = [
            "\n",
            "# a comment\n",
            "   \n",
            "vp 0.5 1\n",
            "p 1\n",
            "cstype bezier\n",
            "curv 0 1 \\\n 1 2\n",
            "mg 1\n",
            "\\\n",
        ][self.rng.below(9)];
        self.lines += text.matches('\n').count();
        self.text.push_str(text);
    }

    fn vertex(&mut self) {
        let xyz = [self.coordinate(), self.coordinate(), self.coordinate()];
        let mut words = vec!["v".to_string()];
        for x in xyz {
            let text = self.number(x);
            words.push(text);
        }
        let (position, color) = match self.rng.below(10) {
            0 => {
                // w a power of two: x / w is exact, checked here in f32 anyway.
                let w = [2.0f32, 0.5, -4.0][self.rng.below(3)];
                words.push(self.number(w));
                (xyz.map(|x| x / w), None)
            }
            1 => {
                let rgb = [0.25f32, 1.0, 0.0].map(|c| c * (self.rng.below(4) as f32));
                for c in rgb {
                    words.push(self.number(c));
                }
                (xyz, Some(rgb))
            }
            _ => (xyz, None),
        };
        self.statement(&words);
        self.positions.push(position);
        self.colors.push(color);
    }

    fn normal(&mut self) {
        let n = match self.rng.below(10) {
            0 => [0.0; 3],
            _ => [self.coordinate(), self.coordinate(), self.coordinate()],
        };
        let mut words = vec!["vn".to_string()];
        for x in n {
            let text = self.number(x);
            words.push(text);
        }
        self.statement(&words);
        self.normals.push(n);
    }

    fn texcoord(&mut self) {
        let words = vec!["vt".into(), "0.5".into(), "1".into()];
        self.statement(&words);
        self.texcoords += 1;
    }

    /// An index of one of `count` elements, absolute or counted back from the last.
    fn index(&mut self, i: usize, count: usize) -> String {
        if self.rng.chance(30) {
            format!("-{}", count - i)
        } else {
            format!("{}", i + 1)
        }
    }

    fn face(&mut self) {
        let n = 3 + self.rng.below(4);
        let mut words = vec!["f".to_string()];
        let mut corners = Vec::new();
        for _ in 0..n {
            let v = self.rng.below(self.positions.len());
            let mut word = self.index(v, self.positions.len());
            let vt =
                (self.texcoords > 0 && self.rng.chance(40)).then(|| self.rng.below(self.texcoords));
            let vn = (!self.normals.is_empty() && self.rng.chance(70))
                .then(|| self.rng.below(self.normals.len()));
            match (vt, vn) {
                (None, None) => {}
                (Some(t), None) => word += &format!("/{}", self.index(t, self.texcoords)),
                (None, Some(n)) => word += &format!("//{}", self.index(n, self.normals.len())),
                (Some(t), Some(n)) => {
                    word += &format!(
                        "/{}/{}",
                        self.index(t, self.texcoords),
                        self.index(n, self.normals.len())
                    )
                }
            }
            words.push(word);
            corners.push((v, vn));
        }
        self.statement(&words);
        // What the face means: the model's copies of its vertices, fanned from the first.
        self.faces_in_model += 1;
        let ids: Vec<u32> = corners.iter().map(|&(v, _)| self.model_vertex(v)).collect();
        let normal = |n: Option<usize>, normals: &[[f32; 3]]| match n {
            Some(n) if normals[n] != [0.0; 3] => normals[n],
            _ => NAN3,
        };
        for k in 2..n {
            self.expected.triangles.push([ids[0], ids[k - 1], ids[k]]);
            self.expected
                .triangle_materials
                .push(self.material.unwrap_or(2));
            if let Some(groups) = &mut self.expected.smoothing_groups {
                groups.push(self.group);
            }
            for c in [0, k - 1, k] {
                let n = normal(corners[c].1, &self.normals);
                self.corner_normals.push(n);
            }
        }
    }

    fn model_vertex(&mut self, v: usize) -> u32 {
        let next = self.mesh_positions.len() as u32;
        *self.model.entry(v).or_insert_with(|| {
            self.mesh_positions.push(self.positions[v]);
            self.mesh_colors.push(self.colors[v]);
            next
        })
    }

    fn new_model(&mut self) {
        if self.faces_in_model > 0 {
            self.model.clear();
            self.faces_in_model = 0;
        }
    }

    fn group_or_object(&mut self) {
        let words = vec![["o", "g"][self.rng.below(2)].to_string(), "part".into()];
        self.statement(&words);
        self.new_model();
    }

    fn usemtl(&mut self) {
        let (name, material) =
            [("m0", Some(0)), ("m1", Some(1)), ("none", None)][self.rng.below(3)];
        self.statement(&["usemtl".into(), name.into()]);
        if material != self.material {
            self.new_model();
        }
        self.material = material;
    }

    fn smoothing(&mut self) {
        let (word, group) = [("off", 0), ("0", 0), ("1", 1), ("42", 42)][self.rng.below(4)];
        self.statement(&["s".into(), word.into()]);
        if !self.any_smoothing {
            self.any_smoothing = true;
            self.expected.smoothing_groups = Some(vec![0; self.expected.triangles.len()]);
        }
        self.group = group;
    }

    /// A random statement (a face only once there are vertices).
    fn any(&mut self) {
        match self.rng.below(100) {
            0..=29 => self.vertex(),
            30..=39 => self.normal(),
            40..=44 => self.texcoord(),
            45..=84 if !self.positions.is_empty() => self.face(),
            85..=88 => self.group_or_object(),
            89..=92 => self.usemtl(),
            93..=95 => self.smoothing(),
            _ => self.filler(),
        }
    }

    fn finish(mut self) -> (String, Expected) {
        let e = &mut self.expected;
        e.positions = self.mesh_positions.iter().map(|&p| bits(p)).collect();
        e.corner_normals = self.corner_normals.iter().map(|&n| bits(n)).collect();
        e.materials = 2 + usize::from(e.triangle_materials.contains(&2));
        // Colours as soon as the file gives one, even on a vertex no face uses.
        e.vertex_colors = self.colors.iter().any(Option::is_some).then(|| {
            self.mesh_colors
                .iter()
                .map(|c| bits(c.unwrap_or(NAN3)))
                .collect()
        });
        (self.text, self.expected)
    }
}

/// What the reader gave, in the terms of `Expected`.
fn as_expected(raw: &RawMesh) -> Expected {
    // Per position or per corner, the same normal at every corner.
    assert!(raw.corner_normals.is_none() || raw.position_normals.is_none());
    let mut raw = raw.clone();
    raw.expand_position_normals();
    let raw = &raw;
    Expected {
        positions: raw.positions.iter().map(|&p| bits(p)).collect(),
        triangles: raw.triangles.clone(),
        corner_normals: raw.corner_normals.as_ref().map_or_else(
            || vec![bits(NAN3); 3 * raw.triangles.len()],
            |n| n.iter().map(|&n| bits(n)).collect(),
        ),
        triangle_materials: raw.triangle_materials.clone(),
        materials: raw.materials.len(),
        smoothing_groups: raw.smoothing_groups.clone(),
        vertex_colors: raw
            .vertex_colors
            .as_ref()
            .map(|c| c.iter().map(|&c| bits(c)).collect()),
    }
}

fn generate(seed: u64, statements: usize) -> (String, Expected) {
    let mut w = Writer::new(seed);
    for _ in 0..statements {
        w.any();
    }
    if w.positions.is_empty() {
        w.vertex();
    }
    w.face();
    w.finish()
}

/// Ways of cutting a file: one piece, pieces of a few statements, and chunks of a few bytes.
fn cuts(rng: &mut Rng) -> Vec<Cuts> {
    let machine = Cuts::for_this_machine();
    vec![
        machine,
        Cuts {
            parallel_bytes: 0,
            threads: 2 + rng.below(6),
            ..machine
        },
        Cuts {
            chunk: 1 + rng.below(300),
            threads: 1 + rng.below(4),
            parallel_bytes: rng.below(200),
        },
    ]
}

#[test]
fn generated_files_give_the_mesh_they_were_written_as() {
    let dir = TempDir::new("generated");
    dir.write("lib.mtl", LIBRARY);
    let mut rng = Rng(0x5eed);
    let mut triangles = 0;
    for seed in 0..300 {
        let (text, expected) = generate(seed, 10 + rng.below(120));
        let path = dir.write("mesh.obj", &text);
        for cuts in cuts(&mut rng) {
            let raw = load_with(&path, cuts).unwrap_or_else(|e| panic!("{e}\n{text}"));
            assert_eq!(
                as_expected(&raw),
                expected,
                "seed {seed}, {cuts:?}:\n{text}"
            );
        }
        triangles += expected.triangles.len();
    }
    // The files are not trivially small.
    assert!(triangles > 5_000, "{triangles}");
}

#[test]
fn a_large_generated_file_read_in_parallel_pieces() {
    let dir = TempDir::new("generated-large");
    dir.write("lib.mtl", LIBRARY);
    let (text, expected) = generate(7, 60_000);
    assert!(text.len() > 2 << 20, "{} bytes", text.len());
    let path = dir.write("mesh.obj", &text);
    let machine = Cuts::for_this_machine();
    for cuts in [
        machine,
        Cuts {
            threads: 5,
            ..machine
        },
        Cuts {
            chunk: 100_000,
            threads: 3,
            parallel_bytes: 0,
        },
    ] {
        let raw = load_with(&path, cuts).unwrap();
        assert!(as_expected(&raw) == expected, "{cuts:?}");
    }
}

/// Bad statements, each with the message it must get; `{n}` is the number of vertices defined.
const BAD: [(&str, &str); 8] = [
    ("v 1 x 2", "v needs 3 numbers; 'x' is not a number"),
    ("v 1 2", "v needs 3 numbers, found 2"),
    ("f 1 1", "face has 2 vertices; at least 3 needed"),
    ("f 1 0 1", "vertex index 0: OBJ indices start at 1"),
    (
        "f 1 1 {n+3}",
        "vertex index {n+3} out of range ({n} defined so far)",
    ),
    (
        "f -{n+1} 1 1",
        "vertex index -{n+1} out of range ({n} defined so far)",
    ),
    ("vt 1", "vt needs 2 numbers, found 1"),
    ("s x", "s needs a smoothing group number or 'off', not 'x'"),
];

#[test]
fn an_error_anywhere_is_reported_at_its_line() {
    let dir = TempDir::new("generated-errors");
    dir.write("lib.mtl", LIBRARY);
    let mut rng = Rng(0xe770);
    for seed in 0..200 {
        let mut w = Writer::new(1000 + seed);
        // Vertices first, so that the bad faces have some to name.
        w.vertex();
        let before = rng.below(if seed % 10 == 0 { 4_000 } else { 150 });
        for _ in 0..before {
            w.any();
        }
        let n = w.positions.len();
        let (bad, message) = BAD[rng.below(BAD.len())];
        let fill = |s: &str| {
            s.replace("{n+3}", &(n + 3).to_string())
                .replace("{n+1}", &(n + 1).to_string())
                .replace("{n}", &n.to_string())
        };
        let words: Vec<String> = fill(bad).split(' ').map(str::to_string).collect();
        let line = w.statement(&words);
        for _ in 0..rng.below(50) {
            w.any();
        }
        let (text, _) = w.finish();
        let path = dir.write("mesh.obj", &text);
        for cuts in cuts(&mut rng) {
            match load_with(&path, cuts) {
                Err(MeshError::Invalid {
                    line: got,
                    message: got_message,
                    ..
                }) => {
                    assert_eq!(
                        (got, got_message.as_str()),
                        (Some(line), fill(message).as_str()),
                        "seed {seed}, {cuts:?}"
                    );
                }
                other => panic!("seed {seed}, {cuts:?}: {other:?}"),
            }
        }
    }
}

#[test]
fn numbers_are_written_back_exactly() {
    // The writer's own check: every form it writes reads back as the same f32.
    let mut w = Writer::new(3);
    let mut text = String::new();
    for _ in 0..10_000 {
        let x = w.coordinate();
        let written = w.number(x);
        writeln!(text, "{written}").unwrap();
    }
    assert!(text.contains('e') && text.contains('+'));
}
