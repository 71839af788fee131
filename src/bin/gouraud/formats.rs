//! `gouraud formats`: the model readers, what each reads and what it leaves out (as f3d's
//! `--list-readers`), from the rules docs/scene-format.md states in full.

/// One reader: the extensions it takes, the `--format` names for standard input, what it
/// reads and what it leaves out.
pub struct Reader {
    pub name: &'static str,
    pub extensions: &'static [&'static str],
    pub reads: &'static str,
    pub ignores: &'static str,
}

pub const READERS: &[Reader] = &[
    Reader {
        name: "OBJ (gouraud's reader; MTL through tobj)",
        extensions: &["obj"],
        reads: "v (positions, w divided out, optional r g b vertex colours), vn (the file's \
                normals), f (polygons fanned), o/g/usemtl (models and materials), mtllib \
                (MTL Ka Kd Ks Ke Ns, beside the file), s (smoothing groups); line \
                continuations and comments",
        ignores: "vt (texture coordinates), l (checked, not drawn), p, vp, curves, surfaces, \
                  MTL textures and d/Ni; a missing MTL is a warning (--strict: an error)",
    },
    Reader {
        name: "PLY (gouraud's reader: ASCII, binary little and big endian)",
        extensions: &["ply"],
        reads: "vertex x y z, nx ny nz (the file's normals), red green blue (vertex colours); \
                face vertex_indices (or vertex_index), polygons fanned",
        ignores: "other vertex and face properties, other elements (edge, material, ...); \
                  one material, the default",
    },
    Reader {
        name: "STL (gouraud's reader: binary and ASCII)",
        extensions: &["stl"],
        reads: "triangles, corners at equal positions welded into one vertex; facet normals \
                (the file's normals, face normals)",
        ignores: "the 16-bit attribute (some tools' colours), the header text; one material, \
                  the default",
    },
    Reader {
        name: "glTF 2.0 (the gltf crate; .gltf with external or data: buffers, .glb)",
        extensions: &["gltf", "glb"],
        reads: "the default scene's nodes and transforms; triangle, strip and fan primitives: \
                POSITION, NORMAL (the file's normals), COLOR_0 (vertex colours), indices; \
                the metallic-roughness factors as ka, kd, ks, n and emission as ke",
        ignores: "textures (a note), points and lines (a note), skins and animations (the \
                  bind pose), alpha; refused: sparse accessors, morph targets",
    },
];

/// The table `gouraud formats` prints.
pub fn text() -> String {
    let mut out = String::from(
        "Model readers (`gouraud render MODEL`; `gouraud render - --format NAME` reads \
         standard input; rules in docs/scene-format.md):\n",
    );
    for r in READERS {
        out.push_str(&format!(
            "\n{}\n  extensions: {}\n  reads:   {}\n  ignores: {}\n",
            r.name,
            crate::joined(r.extensions.iter().map(|e| format!(".{e}")), " "),
            r.reads,
            r.ignores
        ));
    }
    out
}
