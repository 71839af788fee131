//! glTF accessors read from the buffers with checked arithmetic: every element must lie inside
//! its buffer view and the view inside its buffer, whatever the counts, offsets and strides
//! say, so a bad file is an error and never a read out of bounds (the gltf crate's own reader
//! computes `count - 1` and slices unchecked).

use gltf::Accessor;
use gltf::accessor::{DataType, Dimensions};

/// The bytes of each buffer, by index.
pub(super) type Buffers = Vec<Vec<u8>>;

/// The raw bytes of `accessor`'s elements, after every check that they lie within its view
/// and buffer: each element's bytes (at least its size) in turn.
fn elements<'b>(
    accessor: &Accessor,
    buffers: &'b Buffers,
) -> Result<impl Iterator<Item = &'b [u8]>, String> {
    let name = format!("accessor {}", accessor.index());
    if accessor.sparse().is_some() {
        return Err(format!(
            "{name} is sparse, which gouraud does not read (write it out dense)"
        ));
    }
    let Some(view) = accessor.view() else {
        return Err(format!("{name} has no buffer view"));
    };
    let dims = accessor.dimensions();
    if matches!(dims, Dimensions::Mat2 | Dimensions::Mat3 | Dimensions::Mat4) {
        return Err(format!(
            "{name} is a matrix, not a vertex attribute or index list"
        ));
    }
    let kind = accessor.data_type();
    let size = dims.multiplicity() * kind.size();
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(format!(
            "{name}: its view's byteStride {stride} is smaller than an element ({size} bytes)"
        ));
    }
    let buffer = buffers
        .get(view.buffer().index())
        .ok_or_else(|| format!("{name}: buffer {} is missing", view.buffer().index()))?;
    let view_end = view.offset().checked_add(view.length());
    let Some(view_bytes) = view_end.and_then(|end| buffer.get(view.offset()..end)) else {
        return Err(format!(
            "buffer view {} (bytes {}..+{}) lies outside buffer {} ({} bytes)",
            view.index(),
            view.offset(),
            view.length(),
            view.buffer().index(),
            buffer.len()
        ));
    };
    let count = accessor.count();
    let bytes = if count == 0 {
        &[]
    } else {
        let end = (count - 1)
            .checked_mul(stride)
            .and_then(|b| b.checked_add(size))
            .and_then(|b| b.checked_add(accessor.offset()));
        let Some(bytes) = end.and_then(|end| view_bytes.get(accessor.offset()..end)) else {
            return Err(format!(
                "{name}: {count} elements of {size} bytes every {stride} from byte {} do not \
                 fit its buffer view ({} bytes)",
                accessor.offset(),
                view_bytes.len()
            ));
        };
        bytes
    };
    Ok((0..count).map(move |i| &bytes[i * stride..]))
}

/// One component as f32: floats as they are, integers as their values or, `normalized`, by
/// glTF's rules (unsigned c / max, signed max(c / max, -1)).
fn component(bytes: &[u8], kind: DataType, normalized: bool) -> f32 {
    let two = || [bytes[0], bytes[1]];
    match kind {
        DataType::F32 => f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
        DataType::U8 if normalized => f32::from(bytes[0]) / 255.0,
        DataType::U8 => f32::from(bytes[0]),
        DataType::I8 if normalized => (f32::from(bytes[0] as i8) / 127.0).max(-1.0),
        DataType::I8 => f32::from(bytes[0] as i8),
        DataType::U16 if normalized => f32::from(u16::from_le_bytes(two())) / 65535.0,
        DataType::U16 => f32::from(u16::from_le_bytes(two())),
        DataType::I16 if normalized => (f32::from(i16::from_le_bytes(two())) / 32767.0).max(-1.0),
        DataType::I16 => f32::from(i16::from_le_bytes(two())),
        DataType::U32 => u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f32,
    }
}

/// The elements of a float attribute of 3 (or, `rgba`, 3 or 4) components, as [f32; 3].
pub(super) fn vec3(
    accessor: &Accessor,
    buffers: &Buffers,
    rgba: bool,
) -> Result<Vec<[f32; 3]>, String> {
    let dims = accessor.dimensions();
    let ok = dims == Dimensions::Vec3 || (rgba && dims == Dimensions::Vec4);
    if !ok {
        return Err(format!(
            "accessor {} is a {dims:?}, expected {}",
            accessor.index(),
            if rgba { "Vec3 or Vec4" } else { "Vec3" }
        ));
    }
    let (kind, normalized) = (accessor.data_type(), accessor.normalized());
    let step = kind.size();
    Ok(elements(accessor, buffers)?
        .map(|e| [0, 1, 2].map(|k| component(&e[k * step..], kind, normalized)))
        .collect())
}

/// An index list (unsigned scalars, not normalized).
pub(super) fn indices(accessor: &Accessor, buffers: &Buffers) -> Result<Vec<u32>, String> {
    let kind = accessor.data_type();
    if accessor.dimensions() != Dimensions::Scalar
        || !matches!(kind, DataType::U8 | DataType::U16 | DataType::U32)
    {
        return Err(format!(
            "accessor {} holds indices as {:?} {kind:?}; glTF's are unsigned scalars",
            accessor.index(),
            accessor.dimensions()
        ));
    }
    Ok(elements(accessor, buffers)?
        .map(|e| match kind {
            DataType::U8 => u32::from(e[0]),
            DataType::U16 => u32::from(u16::from_le_bytes([e[0], e[1]])),
            _ => u32::from_le_bytes([e[0], e[1], e[2], e[3]]),
        })
        .collect())
}
