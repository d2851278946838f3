//! What a compiled shader declares, read from its SPIR-V: its descriptor bindings (set,
//! binding, kind, the GLSL name, readonly/writeonly), its compute local size and its uniform
//! blocks' sizes and member offsets. build.rs runs `parse` on every shader it compiles and
//! writes the results as the table `SHADERS` (in `$OUT_DIR/reflection.rs`); the passes check
//! what they bind against it at start-up, so a layout cannot disagree with its shader.
//!
//! This file is also compiled into build.rs (`#[path]`), so it depends on nothing but std.

use std::borrow::Cow;
use std::collections::HashMap;
use std::fmt::Write;

/// What a descriptor binding holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BindingKind {
    /// A uniform block.
    UniformBuffer,
    /// A storage buffer block.
    StorageBuffer,
    /// A storage image; the SPIR-V image format (e.g. 1 = Rgba32f) and access.
    StorageImage {
        /// The SPIR-V image format.
        format: u32,
        /// Not declared writeonly.
        readable: bool,
        /// Not declared readonly.
        writable: bool,
    },
    /// Anything else (sampled images, samplers): named, not checked further.
    Other,
}

#[derive(Clone, Debug, PartialEq)]
/// One descriptor binding of a shader.
pub struct Binding {
    /// The descriptor set.
    pub set: u32,
    /// The binding number.
    pub binding: u32,
    /// The GLSL variable name (the block's instance name for buffers).
    pub name: Cow<'static, str>,
    /// What it holds.
    pub kind: BindingKind,
}

#[derive(Clone, Debug, PartialEq)]
/// A uniform block's layout.
pub struct Block {
    /// The GLSL block (type) name, e.g. FrameUniforms.
    pub name: Cow<'static, str>,
    /// Offset of the end of the last member: the bytes the block reads.
    pub size: u32,
    /// (member name, byte offset), in declaration order.
    pub members: Cow<'static, [(Cow<'static, str>, u32)]>,
}

#[derive(Clone, Debug, PartialEq)]
/// What the SPIR-V of one shader declares.
pub struct ShaderInfo {
    /// The file under glsl/, e.g. curvature.comp.
    pub file: Cow<'static, str>,
    /// Compute shaders: the workgroup size.
    pub local_size: Option<[u32; 3]>,
    /// Its descriptor bindings.
    pub bindings: Cow<'static, [Binding]>,
    /// Its uniform blocks.
    pub uniform_blocks: Cow<'static, [Block]>,
    /// The constant_ids of its specialization constants, ascending.
    pub spec_constants: Cow<'static, [u32]>,
}

// The SPIR-V opcodes, decorations and storage classes read here (SPIR-V 1.6 specification).
const OP_NAME: u32 = 5;
const OP_MEMBER_NAME: u32 = 6;
const OP_EXECUTION_MODE: u32 = 16;
const OP_TYPE_INT: u32 = 21;
const OP_TYPE_FLOAT: u32 = 22;
const OP_TYPE_VECTOR: u32 = 23;
const OP_TYPE_MATRIX: u32 = 24;
const OP_TYPE_IMAGE: u32 = 25;
const OP_TYPE_ARRAY: u32 = 28;
const OP_TYPE_STRUCT: u32 = 30;
const OP_TYPE_POINTER: u32 = 32;
const OP_CONSTANT: u32 = 43;
const OP_SPEC_CONSTANT: u32 = 50;
const OP_VARIABLE: u32 = 59;
const OP_DECORATE: u32 = 71;
const OP_MEMBER_DECORATE: u32 = 72;
const OP_EXECUTION_MODE_ID: u32 = 331;
const MODE_LOCAL_SIZE: u32 = 17;
const MODE_LOCAL_SIZE_ID: u32 = 38;
const DECORATION_SPEC_ID: u32 = 1;
const DECORATION_ARRAY_STRIDE: u32 = 6;
const DECORATION_MATRIX_STRIDE: u32 = 7;
const DECORATION_NON_WRITABLE: u32 = 24;
const DECORATION_NON_READABLE: u32 = 25;
const DECORATION_BINDING: u32 = 33;
const DECORATION_DESCRIPTOR_SET: u32 = 34;
const DECORATION_OFFSET: u32 = 35;
const STORAGE_UNIFORM_CONSTANT: u32 = 0;
const STORAGE_UNIFORM: u32 = 2;
const STORAGE_STORAGE_BUFFER: u32 = 12;

/// A SPIR-V literal string: UTF-8, nul-terminated, packed into little-endian words.
fn string(words: &[u32]) -> String {
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).take_while(|&b| b != 0).collect();
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Reads the bindings, local size, uniform blocks and specialization constant ids of one
/// SPIR-V module.
pub fn parse(file: &str, words: &[u32]) -> Result<ShaderInfo, String> {
    if words.len() < 5 || words[0] != 0x0723_0203 {
        return Err(format!("{file}: not a SPIR-V module"));
    }
    let mut names: HashMap<u32, String> = HashMap::new();
    let mut member_names: HashMap<(u32, u32), String> = HashMap::new();
    let mut decorations: HashMap<(u32, u32), u32> = HashMap::new(); // (id, decoration) -> first literal
    let mut member_offsets: HashMap<(u32, u32), u32> = HashMap::new();
    let mut member_matrix_strides: HashMap<(u32, u32), u32> = HashMap::new();
    let mut types: HashMap<u32, Vec<u32>> = HashMap::new(); // id -> [opcode, operands after the result]
    let mut constants: HashMap<u32, u32> = HashMap::new();
    let mut variables: Vec<(u32, u32, u32)> = Vec::new(); // (id, pointer type, storage class)
    let mut local_size = None;
    let mut local_size_ids = None;
    let mut at = 5;
    while at < words.len() {
        let (count, op) = ((words[at] >> 16) as usize, words[at] & 0xffff);
        if count == 0 || at + count > words.len() {
            return Err(format!("{file}: truncated instruction at word {at}"));
        }
        let w = &words[at + 1..at + count];
        match op {
            OP_NAME if !w.is_empty() => {
                names.insert(w[0], string(&w[1..]));
            }
            OP_MEMBER_NAME if w.len() >= 2 => {
                member_names.insert((w[0], w[1]), string(&w[2..]));
            }
            OP_EXECUTION_MODE if w.len() >= 5 && w[1] == MODE_LOCAL_SIZE => local_size = Some([w[2], w[3], w[4]]),
            OP_EXECUTION_MODE_ID if w.len() >= 5 && w[1] == MODE_LOCAL_SIZE_ID => {
                local_size_ids = Some([w[2], w[3], w[4]])
            }
            OP_DECORATE if w.len() >= 2 => {
                decorations.insert((w[0], w[1]), w.get(2).copied().unwrap_or(0));
            }
            OP_MEMBER_DECORATE if w.len() >= 4 && w[2] == DECORATION_OFFSET => {
                member_offsets.insert((w[0], w[1]), w[3]);
            }
            OP_MEMBER_DECORATE if w.len() >= 4 && w[2] == DECORATION_MATRIX_STRIDE => {
                member_matrix_strides.insert((w[0], w[1]), w[3]);
            }
            OP_TYPE_INT | OP_TYPE_FLOAT | OP_TYPE_VECTOR | OP_TYPE_MATRIX | OP_TYPE_IMAGE | OP_TYPE_ARRAY
            | OP_TYPE_STRUCT | OP_TYPE_POINTER
                if !w.is_empty() =>
            {
                types.insert(w[0], std::iter::once(op).chain(w[1..].iter().copied()).collect());
            }
            // A specialization constant counts with its default value.
            OP_CONSTANT | OP_SPEC_CONSTANT if w.len() >= 3 => {
                constants.insert(w[1], w[2]);
            }
            OP_VARIABLE if w.len() >= 3 => variables.push((w[1], w[0], w[2])),
            _ => {}
        }
        at += count;
    }
    if let Some(ids) = local_size_ids {
        let value = |id: u32| {
            constants.get(&id).copied().ok_or_else(|| format!("{file}: local size id {id} is not a constant"))
        };
        local_size = Some([value(ids[0])?, value(ids[1])?, value(ids[2])?]);
    }

    // Bytes a type takes inside a block, from its decorations.
    fn size_of(
        id: u32,
        types: &HashMap<u32, Vec<u32>>,
        constants: &HashMap<u32, u32>,
        decorations: &HashMap<(u32, u32), u32>,
        offsets: &HashMap<(u32, u32), u32>,
        matrix_stride: Option<u32>,
    ) -> Result<u32, String> {
        let t = types.get(&id).ok_or(format!("type {id} unknown"))?;
        let size = |id| size_of(id, types, constants, decorations, offsets, None);
        Ok(match t[0] {
            OP_TYPE_INT | OP_TYPE_FLOAT => t[1] / 8,
            OP_TYPE_VECTOR => size(t[1])? * t[2],
            OP_TYPE_MATRIX => matrix_stride.ok_or(format!("matrix type {id} without MatrixStride"))? * t[2],
            OP_TYPE_ARRAY => {
                let length = constants.get(&t[2]).ok_or(format!("array {id}: length is not a constant"))?;
                let stride =
                    decorations.get(&(id, DECORATION_ARRAY_STRIDE)).ok_or(format!("array {id} without ArrayStride"))?;
                length * stride
            }
            OP_TYPE_STRUCT => {
                let last = t.len() - 2;
                let offset =
                    offsets.get(&(id, last as u32)).ok_or(format!("struct {id}: member {last} has no offset"))?;
                offset + size(t[1 + last])?
            }
            other => return Err(format!("type {id} (opcode {other}) has no size in a block")),
        })
    }

    let mut bindings = Vec::new();
    let mut uniform_blocks = Vec::new();
    for &(id, pointer, storage) in &variables {
        let (Some(&set), Some(&binding)) =
            (decorations.get(&(id, DECORATION_DESCRIPTOR_SET)), decorations.get(&(id, DECORATION_BINDING)))
        else {
            continue;
        };
        let pointee = types.get(&pointer).filter(|t| t[0] == OP_TYPE_POINTER).map(|t| t[2]);
        let pointee = pointee.ok_or_else(|| format!("{file}: variable {id} is not a pointer"))?;
        let ty = types.get(&pointee).cloned().unwrap_or_default();
        let kind = match (storage, ty.first().copied()) {
            (STORAGE_UNIFORM, Some(OP_TYPE_STRUCT)) => BindingKind::UniformBuffer,
            (STORAGE_STORAGE_BUFFER, Some(OP_TYPE_STRUCT)) => BindingKind::StorageBuffer,
            // OpTypeImage: sampled type, dim, depth, arrayed, ms, sampled (2 = storage), format.
            (STORAGE_UNIFORM_CONSTANT, Some(OP_TYPE_IMAGE)) if ty[6] == 2 => BindingKind::StorageImage {
                format: ty[7],
                readable: !decorations.contains_key(&(id, DECORATION_NON_READABLE)),
                writable: !decorations.contains_key(&(id, DECORATION_NON_WRITABLE)),
            },
            _ => BindingKind::Other,
        };
        let name = names.get(&id).cloned().unwrap_or_default();
        if kind == BindingKind::UniformBuffer {
            let mut members = Vec::new();
            for m in 0..(ty.len() - 1) as u32 {
                let offset = member_offsets.get(&(pointee, m)).copied().unwrap_or(0);
                members.push((Cow::Owned(member_names.get(&(pointee, m)).cloned().unwrap_or_default()), offset));
            }
            let size = size_of(pointee, &types, &constants, &decorations, &member_offsets, None).or_else(|_| {
                // The last member is a matrix: its stride is a member decoration.
                let last = (ty.len() - 2) as u32;
                let offset = member_offsets.get(&(pointee, last)).copied().unwrap_or(0);
                let stride = member_matrix_strides.get(&(pointee, last)).copied();
                size_of(ty[1 + last as usize], &types, &constants, &decorations, &member_offsets, stride)
                    .map(|s| offset + s)
            });
            uniform_blocks.push(Block {
                name: Cow::Owned(names.get(&pointee).cloned().unwrap_or_default()),
                size: size.map_err(|e| format!("{file}: uniform block {name}: {e}"))?,
                members: Cow::Owned(members),
            });
        }
        bindings.push(Binding { set, binding, name: Cow::Owned(name), kind });
    }
    bindings.sort_by_key(|b| (b.set, b.binding));
    let mut spec_constants: Vec<u32> =
        decorations.iter().filter(|((_, d), _)| *d == DECORATION_SPEC_ID).map(|(_, &id)| id).collect();
    spec_constants.sort_unstable();
    Ok(ShaderInfo {
        file: Cow::Owned(file.to_string()),
        local_size,
        bindings: Cow::Owned(bindings),
        uniform_blocks: Cow::Owned(uniform_blocks),
        spec_constants: Cow::Owned(spec_constants),
    })
}

/// `shaders` as Rust source: `pub static SHADERS: &[ShaderInfo] = &[...];`, for build.rs.
pub fn to_rust(shaders: &[ShaderInfo]) -> String {
    let mut out = String::from("pub static SHADERS: &[ShaderInfo] = &[\n");
    for s in shaders {
        let _ = writeln!(out, "    ShaderInfo {{\n        file: Cow::Borrowed({:?}),", s.file);
        let _ = writeln!(out, "        local_size: {:?},", s.local_size);
        out.push_str("        bindings: Cow::Borrowed(&[\n");
        for b in s.bindings.iter() {
            let _ = writeln!(
                out,
                "            Binding {{ set: {}, binding: {}, name: Cow::Borrowed({:?}), kind: BindingKind::{:?} }},",
                b.set, b.binding, b.name, b.kind
            );
        }
        out.push_str("        ]),\n        uniform_blocks: Cow::Borrowed(&[\n");
        for block in s.uniform_blocks.iter() {
            let _ = write!(
                out,
                "            Block {{ name: Cow::Borrowed({:?}), size: {}, members: Cow::Borrowed(&[",
                block.name, block.size
            );
            for (name, offset) in block.members.iter() {
                let _ = write!(out, "(Cow::Borrowed({name:?}), {offset}), ");
            }
            out.push_str("]) },\n");
        }
        let _ = writeln!(out, "        ]),\n        spec_constants: Cow::Borrowed(&{:?}),\n    }},", s.spec_constants);
    }
    out.push_str("];\n");
    out
}
