//! Reads glTF accessors, dense or sparse, into vectors. The gltf crate's reader is not
//! used: its offset arithmetic is unchecked (overflow panics on hostile counts and
//! offsets, found by fuzzing), so every byte range here is computed with checked
//! arithmetic and tested against its view and buffer before a byte is read.

use gltf::accessor::sparse::IndexType;
use std::ops::Range;

type ReadResult<T> = Result<T, String>;

/// What one element is and how its bytes decode.
pub struct Element<T> {
    /// Bytes per element in the buffer.
    pub size: usize,
    pub decode: fn(&[u8]) -> T,
    /// The value of elements a sparse accessor without a buffer view does not replace.
    pub zero: T,
}

/// Three little-endian f32s (POSITION, NORMAL and their morph target deltas).
pub const VEC3_F32: Element<[f32; 3]> = Element { size: 12, decode: vec3_f32, zero: [0.0; 3] };

fn vec3_f32(b: &[u8]) -> [f32; 3] {
    [0, 4, 8].map(|k| f32::from_le_bytes([b[k], b[k + 1], b[k + 2], b[k + 3]]))
}

/// An unsigned little-endian integer of 1, 2 or 4 bytes (indices, sparse indices).
pub fn unsigned(size: usize) -> Element<u32> {
    let decode: fn(&[u8]) -> u32 = match size {
        1 => |b| b[0] as u32,
        2 => |b| u16::from_le_bytes([b[0], b[1]]) as u32,
        _ => |b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    };
    Element { size, decode, zero: 0 }
}

/// Reads every element of `accessor` (whose type the caller has checked matches
/// `element`). Sparse accessors start from their buffer view, or from zeros without one,
/// and get their listed elements replaced. `max_bytes` bounds what a view-less sparse
/// accessor may allocate, since its count is backed by no data.
pub fn read<T: Copy>(
    accessor: &gltf::Accessor,
    element: &Element<T>,
    buffers: &[Vec<u8>],
    max_bytes: u64,
) -> ReadResult<Vec<T>> {
    let index = accessor.index();
    let count = accessor.count();
    // glTF requires count >= 1, and the empty case would need its own path below.
    if count == 0 {
        return Err(format!("accessor {index} has count 0; glTF requires at least 1"));
    }
    let mut values = match accessor.view() {
        Some(view) => {
            let stride = view.stride().unwrap_or(element.size);
            if stride < element.size {
                return Err(format!(
                    "buffer view {} has stride {stride} below the element size {}",
                    view.index(),
                    element.size
                ));
            }
            let data = view_bytes(&view, buffers)?;
            let range = elements(accessor.offset(), count, stride, element.size)
                .filter(|r| r.end <= data.len())
                .ok_or_else(|| format!("accessor {index} reads past the end of buffer view {}", view.index()))?;
            let data = &data[range];
            (0..count).map(|i| (element.decode)(&data[i * stride..])).collect()
        }
        None => {
            if (count as u64).saturating_mul(element.size as u64) > max_bytes {
                return Err(format!(
                    "sparse accessor {index} declares {count} elements without a buffer view, more than --max-model-size allows"
                ));
            }
            // No view and no sparse data is caught by the document's validation.
            vec![element.zero; count]
        }
    };
    if let Some(sparse) = accessor.sparse() {
        apply_sparse(index, &sparse, &mut values, element, buffers)?;
    }
    Ok(values)
}

/// Replaces the elements a sparse accessor lists: `count` indices, each below the
/// accessor's count, and as many tightly packed values.
fn apply_sparse<T>(
    index: usize,
    sparse: &gltf::accessor::sparse::Sparse,
    values: &mut [T],
    element: &Element<T>,
    buffers: &[Vec<u8>],
) -> ReadResult<()> {
    let count = sparse.count();
    if count == 0 || count > values.len() {
        return Err(format!(
            "sparse accessor {index} replaces {count} elements of {}; glTF requires 1 to the accessor's count",
            values.len()
        ));
    }
    let indices = sparse.indices();
    let index_element = unsigned(match indices.index_type() {
        IndexType::U8 => 1,
        IndexType::U16 => 2,
        IndexType::U32 => 4,
    });
    let index_bytes =
        sparse_bytes(index, "indices", &indices.view(), indices.offset(), count, index_element.size, buffers)?;
    let replacement_bytes =
        sparse_bytes(index, "values", &sparse.values().view(), sparse.values().offset(), count, element.size, buffers)?;
    let len = values.len();
    for k in 0..count {
        let target = (index_element.decode)(&index_bytes[k * index_element.size..]) as usize;
        let slot = values.get_mut(target).ok_or_else(|| {
            format!("sparse accessor {index}: sparse index {k} is {target}, past the accessor's {len} elements")
        })?;
        *slot = (element.decode)(&replacement_bytes[k * element.size..]);
    }
    Ok(())
}

/// The bytes of a sparse accessor's indices or values: `count` tightly packed elements.
fn sparse_bytes<'a>(
    index: usize,
    what: &str,
    view: &gltf::buffer::View,
    offset: usize,
    count: usize,
    size: usize,
    buffers: &'a [Vec<u8>],
) -> ReadResult<&'a [u8]> {
    // glTF forbids a stride on these views: they are always tightly packed.
    if view.stride().is_some() {
        return Err(format!("sparse accessor {index}: its {what} buffer view {} has a byteStride", view.index()));
    }
    let data = view_bytes(view, buffers)?;
    let range = elements(offset, count, size, size).filter(|r| r.end <= data.len()).ok_or_else(|| {
        format!("sparse accessor {index}: its {what} read past the end of buffer view {}", view.index())
    })?;
    Ok(&data[range])
}

/// The bytes of `view`, refused when they run past its buffer.
fn view_bytes<'a>(view: &gltf::buffer::View, buffers: &'a [Vec<u8>]) -> ReadResult<&'a [u8]> {
    let buffer =
        buffers.get(view.buffer().index()).ok_or_else(|| format!("buffer view {} has no buffer", view.index()))?;
    view.offset()
        .checked_add(view.length())
        .and_then(|end| buffer.get(view.offset()..end))
        .ok_or_else(|| format!("buffer view {} runs past the end of its buffer", view.index()))
}

/// The byte range of `count` (>= 1) elements of `size` bytes, `stride` apart, from
/// `offset`; `None` when it overflows.
fn elements(offset: usize, count: usize, stride: usize, size: usize) -> Option<Range<usize>> {
    let end = (count - 1).checked_mul(stride)?.checked_add(offset)?.checked_add(size)?;
    Some(offset..end)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn element_ranges_overflow_to_none() {
        assert_eq!(elements(4, 3, 12, 12), Some(4..40));
        assert_eq!(elements(0, usize::MAX, 12, 12), None);
        assert_eq!(elements(usize::MAX, 1, 12, 12), None);
    }

    #[test]
    fn unsigned_decodes_each_width() {
        let bytes = [0x01, 0x02, 0x03, 0x04];
        assert_eq!((unsigned(1).decode)(&bytes), 0x01);
        assert_eq!((unsigned(2).decode)(&bytes), 0x0201);
        assert_eq!((unsigned(4).decode)(&bytes), 0x0403_0201);
    }
}
