use std::path::Path;

use base64::Engine as _;
use glam::DVec3;
use serde_json::{Value, json};

use super::*;

/// One triangle (positions, normals, colours as f32, indices as u16), packed in one buffer:
/// the document's JSON with the buffer given by `uri` (None: the GLB's BIN chunk).
fn triangle_doc(uri: Option<String>, nodes: Value, extra: &dyn Fn(&mut Value)) -> (Value, Vec<u8>) {
    let mut bin = Vec::new();
    for p in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        for x in p {
            bin.extend(x.to_le_bytes());
        }
    }
    for _ in 0..3 {
        for x in [0.0f32, 0.0, 1.0] {
            bin.extend(x.to_le_bytes());
        }
    }
    for c in [
        [1.0f32, 0.0, 0.0, 1.0],
        [0.0, 1.0, 0.0, 1.0],
        [0.0, 0.0, 1.0, 1.0],
    ] {
        for x in c {
            bin.extend(x.to_le_bytes());
        }
    }
    for i in [0u16, 1, 2, 0] {
        bin.extend(i.to_le_bytes());
    }
    let mut buffer = json!({ "byteLength": bin.len() });
    if let Some(uri) = uri {
        buffer["uri"] = Value::String(uri);
    }
    let mut doc = json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": nodes,
        "meshes": [{ "primitives": [{
            "attributes": { "POSITION": 0, "NORMAL": 1, "COLOR_0": 2 },
            "indices": 3,
            "material": 0
        }]}],
        "materials": [{ "pbrMetallicRoughness": {
            "baseColorFactor": [0.5, 0.5, 0.5, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5
        }}],
        "buffers": [buffer],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 36 },
            { "buffer": 0, "byteOffset": 36, "byteLength": 36 },
            { "buffer": 0, "byteOffset": 72, "byteLength": 48 },
            { "buffer": 0, "byteOffset": 120, "byteLength": 6 }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
              "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0] },
            { "bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3" },
            { "bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC4" },
            { "bufferView": 3, "componentType": 5123, "count": 3, "type": "SCALAR" }
        ]
    });
    extra(&mut doc);
    (doc, bin)
}

fn glb(doc: &Value, bin: &[u8]) -> Vec<u8> {
    let mut json = serde_json::to_vec(doc).unwrap();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend(b"glTF");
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

fn no_files(uri: &str) -> Result<Vec<u8>, String> {
    Err(format!("{uri}: no files in this test"))
}

fn plain_node() -> Value {
    json!([{ "mesh": 0 }])
}

#[test]
fn embedded_external_and_binary_buffers_read_the_same_mesh() {
    let path = Path::new("t.gltf");
    let (_, bin) = triangle_doc(None, plain_node(), &|_| {});
    let data = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    let (embedded, _) = triangle_doc(Some(data), plain_node(), &|_| {});
    let want = parse_gltf(path, &serde_json::to_vec(&embedded).unwrap(), &no_files).unwrap();
    assert_eq!(
        want.positions,
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    );
    assert_eq!(want.triangles, vec![[0, 1, 2]]);
    // One normal per vertex.
    assert!(want.corner_normals.is_none());
    assert_eq!(want.position_normals.as_ref().unwrap()[0], [0.0, 0.0, 1.0]);
    // COLOR_0 times the diffuse colour (0.5 base, not metallic).
    assert_eq!(want.vertex_colors.as_ref().unwrap()[0], [0.5, 0.0, 0.0]);
    assert_eq!(want.materials[0].kd, DVec3::splat(0.5));
    assert_eq!(want.materials[0].shininess, 250.0);
    let (external, _) = triangle_doc(Some("my%20buffer.bin".into()), plain_node(), &|_| {});
    let read = |uri: &str| {
        assert_eq!(uri, "my%20buffer.bin");
        assert_eq!(percent_decode(uri).unwrap(), "my buffer.bin");
        Ok(bin.clone())
    };
    let got = parse_gltf(path, &serde_json::to_vec(&external).unwrap(), &read).unwrap();
    assert_eq!(got, want);
    let (doc, _) = triangle_doc(None, plain_node(), &|_| {});
    let got = parse_gltf(Path::new("t.glb"), &glb(&doc, &bin), &no_files).unwrap();
    assert_eq!(got, want);
}

#[test]
fn node_transforms_compose_and_a_mirror_keeps_its_front() {
    // Node 0 translates by x + 10 and has child 1, which mirrors in x (scale -1).
    let nodes = json!([
        { "translation": [10.0, 0.0, 0.0], "children": [1] },
        { "scale": [-1.0, 1.0, 1.0], "mesh": 0 }
    ]);
    let (doc, bin) = triangle_doc(None, nodes, &|_| {});
    let raw = parse_gltf(Path::new("t.glb"), &glb(&doc, &bin), &no_files).unwrap();
    assert_eq!(
        raw.positions,
        vec![[10.0, 0.0, 0.0], [9.0, 0.0, 0.0], [10.0, 1.0, 0.0]]
    );
    // Mirrored, so its first two corners swap: still counter-clockwise seen from +z.
    assert_eq!(raw.triangles, vec![[1, 0, 2]]);
    // The normal by the inverse transpose: (0, 0, 1) stays.
    assert_eq!(raw.position_normals.as_ref().unwrap()[1], [0.0, 0.0, 1.0]);
}

#[test]
fn what_gouraud_does_not_read_is_a_clear_error_or_a_note() {
    let path = Path::new("t.gltf");
    let (_, bin) = triangle_doc(None, plain_node(), &|_| {});
    let data = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    let with = |f: &dyn Fn(&mut Value)| {
        let (doc, _) = triangle_doc(Some(data.clone()), plain_node(), f);
        parse_gltf(path, &serde_json::to_vec(&doc).unwrap(), &no_files)
    };
    let err = with(&|d| {
        d["accessors"][0]["sparse"] = json!({
            "count": 1,
            "indices": { "bufferView": 3, "componentType": 5123 },
            "values": { "bufferView": 0 }
        })
    })
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("mesh 0 primitive 0: accessor 0 is sparse"),
        "{err}"
    );
    let err = with(&|d| d["meshes"][0]["primitives"][0]["targets"] = json!([{ "POSITION": 0 }]))
        .unwrap_err()
        .to_string();
    assert!(err.contains("morph targets"), "{err}");
    let err = with(&|d| d["accessors"][0]["count"] = json!(4))
        .unwrap_err()
        .to_string();
    assert!(err.contains("do not fit its buffer view"), "{err}");
    let err = with(&|d| d["bufferViews"][3]["byteLength"] = json!(4))
        .unwrap_err()
        .to_string();
    assert!(err.contains("accessor 3"), "{err}");
    let raw = with(&|d| {
        d["textures"] = json!([{ "source": 0 }]);
        d["images"] = json!([{ "uri": "wood.png" }]);
    })
    .unwrap();
    assert_eq!(raw.notes.len(), 1);
    assert!(!raw.notes[0].warning);
    assert!(
        raw.notes[0].message.contains("1 textures are not read"),
        "{:?}",
        raw.notes
    );
    let err = with(&|d| d["buffers"][0]["uri"] = json!("file:///etc/passwd"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("only paths relative"), "{err}");
    let err = with(&|d| d["nodes"] = json!([{ "mesh": 0, "children": [0] }])).unwrap_err();
    assert!(err.to_string().contains("node 0"), "{err}");
}

#[test]
fn a_truncated_glb_names_the_byte() {
    let (doc, bin) = triangle_doc(None, plain_node(), &|_| {});
    let full = glb(&doc, &bin);
    let path = Path::new("t.glb");
    let err = parse_gltf(path, &full[..full.len() - 10], &no_files)
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with(&format!("t.glb: at byte {}: truncated", full.len() - 10)),
        "{err}"
    );
    let err = parse_gltf(path, &full[..10], &no_files)
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("t.glb: at byte 8: truncated"), "{err}");
    // The header's length kept, a chunk's made too long.
    let mut long = full.clone();
    long[12] = 0xff;
    let err = parse_gltf(path, &long, &no_files).unwrap_err().to_string();
    assert!(
        err.starts_with("t.glb: at byte 12: truncated: a chunk"),
        "{err}"
    );
}

#[test]
fn a_buffer_must_hold_its_byte_length_exactly() {
    let path = Path::new("t.gltf");
    let (doc, bin) = triangle_doc(Some("t.bin".to_string()), plain_node(), &|_| {});
    let json = serde_json::to_vec(&doc).unwrap();
    let exact = |_: &str| Ok(bin.clone());
    parse_gltf(path, &json, &exact).unwrap();
    for extra in [1usize, 4] {
        let longer = |_: &str| Ok([bin.clone(), vec![0; extra]].concat());
        let err = parse_gltf(path, &json, &longer).unwrap_err().to_string();
        assert_eq!(
            err,
            format!(
                "t.gltf: buffer 0 holds {} bytes, its byteLength says {}",
                bin.len() + extra,
                bin.len()
            )
        );
    }
    // A GLB's BIN chunk is padded to 4 bytes: up to 3 past byteLength (the spec).
    let (padded, _) = triangle_doc(None, plain_node(), &|d| {
        d["buffers"][0]["byteLength"] = json!(bin.len() - 2)
    });
    parse_gltf(Path::new("t.glb"), &glb(&padded, &bin), &no_files).unwrap();
    let (doc, _) = triangle_doc(None, plain_node(), &|_| {});
    let err = parse_gltf(
        Path::new("t.glb"),
        &glb(&doc, &[bin.clone(), vec![0; 4]].concat()),
        &no_files,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("its byteLength says"), "{err}");
}

#[test]
fn extras_may_be_any_json_value_and_the_version_must_be_2() {
    let path = Path::new("t.gltf");
    let (_, bin) = triangle_doc(None, plain_node(), &|_| {});
    let data = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    let with = |f: &dyn Fn(&mut Value)| {
        let (doc, _) = triangle_doc(Some(data.clone()), plain_node(), f);
        parse_gltf(path, &serde_json::to_vec(&doc).unwrap(), &no_files)
    };
    with(&|d| {
        d["extras"] = json!(5);
        d["asset"]["extras"] = json!("a note");
        d["nodes"][0]["extras"] = json!([1, 2]);
        d["meshes"][0]["extras"] = json!(null);
        d["accessors"][0]["extras"] = json!(true);
        d["materials"][0]["extras"] = json!({ "any": "object" });
    })
    .unwrap();
    for version in ["2.0", "2.1"] {
        with(&|d| d["asset"]["version"] = json!(version)).unwrap();
    }
    for (key, version) in [
        ("version", "1.0"),
        ("version", "3.0"),
        ("version", "2"),
        ("minVersion", "3.0"),
    ] {
        let err = with(&|d| d["asset"][key] = json!(version))
            .unwrap_err()
            .to_string();
        assert_eq!(
            err,
            format!("t.gltf: asset.{key} {version:?}: gouraud reads glTF 2.x only")
        );
    }
}
