//! Project-facing HDF5 API over the pure-Rust `hdf5-pure` crate.
//!
//! Three pieces:
//! - [`H5Tree`]: an in-memory tree of groups, datasets and attributes,
//!   serialized in one go and written atomically ([`H5Tree::write_atomic`]).
//!   Used for packings and any file that is produced whole.
//! - [`H5File`]: read back datasets, text and attributes, with the element
//!   type checked (a packing written as f64 is never silently read as f32).
//! - [`RunFile`] (in [`run`]): the output of one simulation, which grows by
//!   snapshots and time series while the run goes on and still never shows a
//!   half-written file under its final name.
//!
//! Layout conventions (the run loop and readers rely on them):
//! ```text
//! /case/text                         scalar UTF-8 string: the case file as given
//! /packing/{position (n×2) m, radius (n) m, ...} + attributes
//! /snapshots/000123/{position (n×2) m, velocity (n×2) m/s,
//!                    angular_velocity (n) rad/s, radius (n) m, exposed (n) u8}
//!                    attributes time_s [s], tau [-], step [-]
//! /snapshots/000123/gas/{density, velocity_r, velocity_theta, pressure,
//!                    alpha (n_θ×n_r), r (n_r), theta (n_θ)}   gas modes
//! /gas_grid/{node_xy (nodes×2) m, segments}   gas modes (output::xdmf)
//! /timeseries/time_s (m) s, /timeseries/<name> (m) f64, attribute `unit`
//! ```
//! 2D arrays are row-major (C order, as h5py/numpy read them): `position[i]`
//! is `[x_i, y_i]`.
//!
//! Files are bitwise deterministic: the same tree gives the same bytes
//! (members are written in name order, no timestamps).

pub mod run;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use hdf5_pure::{AttrValue, DType, DatasetBuilder};

use crate::output::atomic::write_atomic;
use crate::{Error, Result};

pub use run::{RunFile, Snapshot, SnapshotData, SnapshotLayout, TimeSeries};

mod sealed {
    pub trait Sealed {}
}

/// Element types our datasets may hold: f64, f32, i64, u32, u8.
///
/// Sealed: the set is what h5py, h5dump and our reader agree on and what the
/// project needs (floats for physics, i64/u32 for ids and counts, u8 for flags).
pub trait Element:
    Copy + PartialEq + std::fmt::Debug + hdf5_pure::H5Element + sealed::Sealed
{
    /// Type name used in error messages ("f64", ...).
    const NAME: &'static str;
    /// The HDF5 type the reader expects for this element.
    #[doc(hidden)]
    fn dtype() -> DType;
    /// Wrap owned values as [`Data`].
    fn into_data(values: Vec<Self>) -> Data;
}

macro_rules! element {
    ($t:ty, $variant:ident, $name:literal) => {
        impl sealed::Sealed for $t {}
        impl Element for $t {
            const NAME: &'static str = $name;
            fn dtype() -> DType {
                DType::$variant
            }
            fn into_data(values: Vec<Self>) -> Data {
                Data::$variant(values)
            }
        }
    };
}
element!(f64, F64, "f64");
element!(f32, F32, "f32");
element!(i64, I64, "i64");
element!(u32, U32, "u32");
element!(u8, U8, "u8");

/// Owned dataset values of one element type.
#[derive(Debug, Clone, PartialEq)]
pub enum Data {
    F64(Vec<f64>),
    F32(Vec<f32>),
    I64(Vec<i64>),
    U32(Vec<u32>),
    U8(Vec<u8>),
}

impl Data {
    /// Number of elements.
    pub fn len(&self) -> usize {
        match self {
            Data::F64(v) => v.len(),
            Data::F32(v) => v.len(),
            Data::I64(v) => v.len(),
            Data::U32(v) => v.len(),
            Data::U8(v) => v.len(),
        }
    }

    /// True when there are no elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn fill(&self, b: &mut DatasetBuilder) {
        match self {
            Data::F64(v) => b.with_f64_data(v),
            Data::F32(v) => b.with_f32_data(v),
            Data::I64(v) => b.with_i64_data(v),
            Data::U32(v) => b.with_u32_data(v),
            Data::U8(v) => b.with_u8_data(v),
        };
    }
}

/// An attribute value. Text is written as a variable-length UTF-8 string
/// (h5py returns a `str`); numbers as 64-bit scalars or 1D arrays.
#[derive(Debug, Clone, PartialEq)]
pub enum Attr {
    F64(f64),
    I64(i64),
    Text(String),
    F64Array(Vec<f64>),
    I64Array(Vec<i64>),
}

impl Attr {
    /// The value as f64 if it is a float or an integer exactly representable
    /// as one (|i| <= 2^53).
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Attr::F64(x) => Some(*x),
            Attr::I64(i) if i.unsigned_abs() <= 1u64 << 53 => Some(*i as f64),
            _ => None,
        }
    }

    /// The value as i64 if it is an integer.
    pub fn as_i64(&self) -> Option<i64> {
        match self {
            Attr::I64(i) => Some(*i),
            _ => None,
        }
    }

    /// The value as text if it is a string.
    pub fn as_text(&self) -> Option<&str> {
        match self {
            Attr::Text(s) => Some(s),
            _ => None,
        }
    }

    fn to_h5(&self) -> AttrValue {
        match self {
            Attr::F64(x) => AttrValue::F64(*x),
            Attr::I64(i) => AttrValue::I64(*i),
            Attr::Text(s) => AttrValue::VarLenString(s.clone()),
            Attr::F64Array(v) => AttrValue::F64Array(v.clone()),
            Attr::I64Array(v) => AttrValue::I64Array(v.clone()),
        }
    }

    /// Convert what a file holds; `None` for kinds we never write (compound,
    /// references, u64 beyond i64, ...).
    fn from_h5(value: AttrValue) -> Option<Attr> {
        Some(match value {
            AttrValue::F64(x) => Attr::F64(x),
            AttrValue::F32(x) => Attr::F64(f64::from(x)),
            AttrValue::I64(i) => Attr::I64(i),
            AttrValue::I32(i) => Attr::I64(i.into()),
            AttrValue::I16(i) => Attr::I64(i.into()),
            AttrValue::I8(i) => Attr::I64(i.into()),
            AttrValue::U32(i) => Attr::I64(i.into()),
            AttrValue::U16(i) => Attr::I64(i.into()),
            AttrValue::U8(i) => Attr::I64(i.into()),
            AttrValue::U64(i) => Attr::I64(i64::try_from(i).ok()?),
            AttrValue::F64Array(v) => Attr::F64Array(v),
            AttrValue::F32Array(v) => Attr::F64Array(v.into_iter().map(f64::from).collect()),
            AttrValue::I64Array(v) => Attr::I64Array(v),
            AttrValue::I32Array(v) => Attr::I64Array(v.into_iter().map(i64::from).collect()),
            other => Attr::Text(other.as_str()?.to_owned()),
        })
    }
}

impl From<f64> for Attr {
    fn from(x: f64) -> Self {
        Attr::F64(x)
    }
}
impl From<i64> for Attr {
    fn from(i: i64) -> Self {
        Attr::I64(i)
    }
}
impl From<u32> for Attr {
    fn from(i: u32) -> Self {
        Attr::I64(i.into())
    }
}
impl From<&str> for Attr {
    fn from(s: &str) -> Self {
        Attr::Text(s.to_owned())
    }
}
impl From<String> for Attr {
    fn from(s: String) -> Self {
        Attr::Text(s)
    }
}
impl From<Vec<f64>> for Attr {
    fn from(v: Vec<f64>) -> Self {
        Attr::F64Array(v)
    }
}
impl From<Vec<i64>> for Attr {
    fn from(v: Vec<i64>) -> Self {
        Attr::I64Array(v)
    }
}

/// Split an HDF5 path ("/a/b", "a/b", "/" for the root) into link names,
/// refusing empty, "." and ".." components.
pub(crate) fn split_path(path: &str) -> Result<Vec<&str>> {
    let trimmed = path.trim_matches('/');
    if trimmed.is_empty() {
        return Ok(Vec::new());
    }
    let parts: Vec<&str> = trimmed.split('/').collect();
    for p in &parts {
        if p.is_empty() || *p == "." || *p == ".." {
            return Err(Error::Invalid(format!(
                "HDF5 path '{path}': empty, '.' or '..' component (use names like /group/dataset)"
            )));
        }
    }
    Ok(parts)
}

/// One dataset in an [`H5Tree`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum DatasetValue {
    /// Numeric array, row-major, with its shape.
    Array { data: Data, shape: Vec<u64> },
    /// Scalar variable-length UTF-8 string.
    Text(String),
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DatasetNode {
    pub(crate) value: DatasetValue,
    pub(crate) attrs: BTreeMap<String, Attr>,
}

impl DatasetNode {
    /// Configure an `hdf5-pure` dataset builder with this node.
    pub(crate) fn fill(&self, b: &mut DatasetBuilder) {
        match &self.value {
            DatasetValue::Array { data, shape } => {
                data.fill(b);
                b.with_shape(shape);
            }
            DatasetValue::Text(s) => {
                b.with_vlen_strings(&[s.as_str()]).with_shape(&[]);
            }
        }
        for (name, value) in &self.attrs {
            b.set_attr(name, value.to_h5());
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Node {
    Group(GroupNode),
    Dataset(DatasetNode),
}

#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct GroupNode {
    pub(crate) children: BTreeMap<String, Node>,
    pub(crate) attrs: BTreeMap<String, Attr>,
}

/// An in-memory HDF5 file: build it, then [`write_atomic`](Self::write_atomic)
/// (or [`to_bytes`](Self::to_bytes)). Paths are absolute or relative to the
/// root ("/packing/position" == "packing/position"); missing parent groups
/// are created on the way.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct H5Tree {
    root: GroupNode,
}

impl H5Tree {
    /// An empty file (root group only).
    pub fn new() -> Self {
        Self::default()
    }

    /// Create the group at `path` (and its parents); a no-op if it exists.
    pub fn create_group(&mut self, path: &str) -> Result<()> {
        let parts = split_path(path)?;
        self.group_mut(path, &parts).map(|_| ())
    }

    /// Write a numeric dataset of the given `shape` (row-major; the product of
    /// `shape` must equal `data.len()`). Replaces a dataset already there.
    pub fn write<T: Element>(
        &mut self,
        path: &str,
        shape: &[usize],
        data: impl Into<Vec<T>>,
    ) -> Result<()> {
        let data = data.into();
        check_shape(path, shape, data.len())?;
        let value = DatasetValue::Array {
            data: T::into_data(data),
            shape: shape.iter().map(|&s| s as u64).collect(),
        };
        self.put_dataset(path, value)
    }

    /// Write a 1D dataset (shape `[data.len()]`).
    pub fn write_1d<T: Element>(&mut self, path: &str, data: impl Into<Vec<T>>) -> Result<()> {
        let data = data.into();
        let n = data.len();
        self.write(path, &[n], data)
    }

    /// Write an n×2 f64 dataset from points (row i = `[x_i, y_i]`), e.g.
    /// positions in m. (`glam::DVec2::to_array` gives the rows.)
    pub fn write_vec2(&mut self, path: &str, points: &[[f64; 2]]) -> Result<()> {
        self.write(path, &[points.len(), 2], points.as_flattened())
    }

    /// Write a scalar UTF-8 string dataset (e.g. `/case/text`).
    pub fn write_text(&mut self, path: &str, text: &str) -> Result<()> {
        self.put_dataset(path, DatasetValue::Text(text.to_owned()))
    }

    /// Set an attribute on the group or dataset at `path` ("/" for the root).
    /// A missing group is created; a missing dataset cannot be, so write the
    /// dataset first.
    pub fn set_attr(&mut self, path: &str, name: &str, value: impl Into<Attr>) -> Result<()> {
        check_attr_name(path, name)?;
        let parts = split_path(path)?;
        let value = value.into();
        if let Some((last, parents)) = parts.split_last() {
            let parent = self.group_mut(path, parents)?;
            if let Some(Node::Dataset(ds)) = parent.children.get_mut(*last) {
                ds.attrs.insert(name.to_owned(), value);
                return Ok(());
            }
        }
        let group = self.group_mut(path, &parts)?;
        group.attrs.insert(name.to_owned(), value);
        Ok(())
    }

    /// Serialize to HDF5 bytes (superblock v2+, latest-format object headers).
    pub fn to_bytes(&self) -> Result<Vec<u8>> {
        let mut builder = hdf5_pure::FileBuilder::new();
        emit_group(&mut builder, &self.root);
        builder
            .finish()
            .map_err(|e| Error::Run(format!("HDF5 serialization failed: {e}")))
    }

    /// Serialize and write to `path` atomically.
    pub fn write_atomic(&self, path: &Path) -> Result<()> {
        let bytes = self.to_bytes()?;
        write_atomic(path, &bytes)
    }

    pub(crate) fn root(&self) -> &GroupNode {
        &self.root
    }

    fn put_dataset(&mut self, path: &str, value: DatasetValue) -> Result<()> {
        let parts = split_path(path)?;
        let Some((last, parents)) = parts.split_last() else {
            return Err(Error::Invalid(format!(
                "HDF5 path '{path}': a dataset needs a name (the root is a group)"
            )));
        };
        let parent = self.group_mut(path, parents)?;
        let attrs = match parent.children.remove(*last) {
            Some(Node::Group(g)) => {
                // Put it back: a dataset must not silently replace a group.
                parent.children.insert((*last).to_owned(), Node::Group(g));
                return Err(Error::Invalid(format!(
                    "HDF5 path '{path}' is a group, cannot write a dataset there"
                )));
            }
            // Rewriting a dataset keeps its attributes.
            Some(Node::Dataset(old)) => old.attrs,
            None => BTreeMap::new(),
        };
        parent.children.insert(
            (*last).to_owned(),
            Node::Dataset(DatasetNode { value, attrs }),
        );
        Ok(())
    }

    fn group_mut(&mut self, path: &str, parts: &[&str]) -> Result<&mut GroupNode> {
        let mut group = &mut self.root;
        for part in parts {
            let node = group
                .children
                .entry((*part).to_owned())
                .or_insert_with(|| Node::Group(GroupNode::default()));
            group = match node {
                Node::Group(g) => g,
                Node::Dataset(_) => {
                    return Err(Error::Invalid(format!(
                        "HDF5 path '{path}': '{part}' is a dataset, not a group"
                    )))
                }
            };
        }
        Ok(group)
    }
}

pub(crate) fn check_shape(path: &str, shape: &[usize], len: usize) -> Result<()> {
    if shape.is_empty() || shape.len() > 32 {
        return Err(Error::Invalid(format!(
            "HDF5 dataset '{path}': rank {} outside 1..=32",
            shape.len()
        )));
    }
    let count = shape
        .iter()
        .try_fold(1usize, |acc, &s| acc.checked_mul(s))
        .ok_or_else(|| {
            Error::Invalid(format!("HDF5 dataset '{path}': shape {shape:?} overflows"))
        })?;
    if count != len {
        return Err(Error::Invalid(format!(
            "HDF5 dataset '{path}': shape {shape:?} holds {count} elements but {len} were given"
        )));
    }
    Ok(())
}

fn check_attr_name(path: &str, name: &str) -> Result<()> {
    if name.is_empty() {
        return Err(Error::Invalid(format!(
            "HDF5 attribute on '{path}': the name must not be empty"
        )));
    }
    Ok(())
}

/// What `FileBuilder` (the root) and `GroupBuilder` share; lets one function
/// emit any group.
trait GroupSink {
    fn dataset(&mut self, name: &str) -> &mut DatasetBuilder;
    fn group(&mut self, name: &str) -> hdf5_pure::GroupBuilder;
    fn add(&mut self, group: hdf5_pure::FinishedGroup);
    fn attr(&mut self, name: &str, value: AttrValue);
}

impl GroupSink for hdf5_pure::FileBuilder {
    fn dataset(&mut self, name: &str) -> &mut DatasetBuilder {
        self.create_dataset(name)
    }
    fn group(&mut self, name: &str) -> hdf5_pure::GroupBuilder {
        self.create_group(name)
    }
    fn add(&mut self, group: hdf5_pure::FinishedGroup) {
        self.add_group(group)
    }
    fn attr(&mut self, name: &str, value: AttrValue) {
        self.set_attr(name, value);
    }
}

impl GroupSink for hdf5_pure::GroupBuilder {
    fn dataset(&mut self, name: &str) -> &mut DatasetBuilder {
        self.create_dataset(name)
    }
    fn group(&mut self, name: &str) -> hdf5_pure::GroupBuilder {
        self.create_group(name)
    }
    fn add(&mut self, group: hdf5_pure::FinishedGroup) {
        self.add_group(group)
    }
    fn attr(&mut self, name: &str, value: AttrValue) {
        self.set_attr(name, value);
    }
}

fn emit_group(sink: &mut impl GroupSink, group: &GroupNode) {
    for (name, value) in &group.attrs {
        sink.attr(name, value.to_h5());
    }
    for (name, node) in &group.children {
        match node {
            Node::Dataset(ds) => ds.fill(sink.dataset(name)),
            Node::Group(g) => {
                let mut child = sink.group(name);
                emit_group(&mut child, g);
                sink.add(child.finish());
            }
        }
    }
}

/// A read-only HDF5 file. Errors name the file and the HDF5 path; a file that
/// is not HDF5 or lacks what is asked for is [`Error::Invalid`] (bad input),
/// an unreadable one [`Error::Io`].
pub struct H5File {
    path: PathBuf,
    inner: hdf5_pure::File,
}

impl std::fmt::Debug for H5File {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("H5File").field("path", &self.path).finish()
    }
}

impl H5File {
    /// Open `path` for reading.
    pub fn open(path: &Path) -> Result<Self> {
        // Read the whole file: our files are read once, front to back, and an
        // in-memory parse needs no file handle kept open.
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        Self::from_bytes(path, bytes)
    }

    /// Parse HDF5 bytes; `path` is only used in messages.
    pub fn from_bytes(path: &Path, bytes: Vec<u8>) -> Result<Self> {
        if !hdf5_pure::is_hdf5_bytes(&bytes) {
            return Err(Error::Invalid(format!(
                "{}: not an HDF5 file (no HDF5 signature)",
                path.display()
            )));
        }
        let unreadable = |e: hdf5_pure::Error| {
            Error::Invalid(format!("{}: unreadable HDF5 file: {e}", path.display()))
        };
        let inner = hdf5_pure::File::from_bytes(bytes).map_err(unreadable)?;
        // The parse is lazy; walk the root group now so a truncated or
        // corrupt file is refused at open, not at some later read.
        let root = inner.root();
        root.groups().map_err(unreadable)?;
        root.datasets().map_err(unreadable)?;
        root.attrs().map_err(unreadable)?;
        Ok(Self {
            path: path.to_path_buf(),
            inner,
        })
    }

    /// The file this was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn err(&self, what: &str, e: impl std::fmt::Display) -> Error {
        Error::Invalid(format!("{}: {what}: {e}", self.path.display()))
    }

    fn dataset(&self, path: &str) -> Result<hdf5_pure::Dataset> {
        let parts = split_path(path)?;
        self.inner
            .dataset(&parts.join("/"))
            .map_err(|e| self.err(&format!("dataset '{path}'"), e))
    }

    fn group(&self, path: &str) -> Result<hdf5_pure::Group> {
        let parts = split_path(path)?;
        if parts.is_empty() {
            return Ok(self.inner.root());
        }
        self.inner
            .group(&parts.join("/"))
            .map_err(|e| self.err(&format!("group '{path}'"), e))
    }

    /// True if a dataset exists at `path`.
    pub fn has_dataset(&self, path: &str) -> bool {
        self.dataset(path).is_ok()
    }

    /// True if a group exists at `path`.
    pub fn has_group(&self, path: &str) -> bool {
        self.group(path).is_ok()
    }

    /// Shape of the dataset at `path` (empty for a scalar).
    pub fn shape(&self, path: &str) -> Result<Vec<usize>> {
        let ds = self.dataset(path)?;
        let shape = ds
            .shape()
            .map_err(|e| self.err(&format!("dataset '{path}' shape"), e))?;
        shape
            .into_iter()
            .map(|s| {
                usize::try_from(s)
                    .map_err(|_| self.err(&format!("dataset '{path}'"), "extent exceeds memory"))
            })
            .collect()
    }

    /// Read the numeric dataset at `path` as `T`, with its shape. The stored
    /// element type must be exactly `T` (no silent narrowing or widening).
    pub fn read<T: Element>(&self, path: &str) -> Result<(Vec<T>, Vec<usize>)> {
        let ds = self.dataset(path)?;
        let dtype = ds
            .dtype()
            .map_err(|e| self.err(&format!("dataset '{path}' type"), e))?;
        if dtype != T::dtype() {
            return Err(self.err(
                &format!("dataset '{path}'"),
                format!("holds {dtype}, expected {}", T::NAME),
            ));
        }
        let shape = self.shape(path)?;
        let values = ds
            .read::<T>()
            .map_err(|e| self.err(&format!("dataset '{path}' data"), e))?;
        let expected: usize = shape.iter().product();
        if values.len() != expected {
            return Err(self.err(
                &format!("dataset '{path}'"),
                format!("{} values for shape {shape:?}", values.len()),
            ));
        }
        Ok((values, shape))
    }

    /// Read a 1D dataset as `T`.
    pub fn read_1d<T: Element>(&self, path: &str) -> Result<Vec<T>> {
        let (values, shape) = self.read::<T>(path)?;
        if shape.len() != 1 {
            return Err(self.err(
                &format!("dataset '{path}'"),
                format!("shape {shape:?}, expected 1D"),
            ));
        }
        Ok(values)
    }

    /// Read an n×2 f64 dataset as points (row i = `[x_i, y_i]`).
    pub fn read_vec2(&self, path: &str) -> Result<Vec<[f64; 2]>> {
        let (values, shape) = self.read::<f64>(path)?;
        if shape.len() != 2 || shape[1] != 2 {
            return Err(self.err(
                &format!("dataset '{path}'"),
                format!("shape {shape:?}, expected n×2"),
            ));
        }
        Ok(values.chunks_exact(2).map(|xy| [xy[0], xy[1]]).collect())
    }

    /// Read a scalar (or one-element) string dataset.
    pub fn read_text(&self, path: &str) -> Result<String> {
        let ds = self.dataset(path)?;
        let mut strings = ds
            .read_string()
            .map_err(|e| self.err(&format!("dataset '{path}' text"), e))?;
        if strings.len() != 1 {
            return Err(self.err(
                &format!("dataset '{path}'"),
                format!("{} strings, expected one", strings.len()),
            ));
        }
        Ok(strings.remove(0))
    }

    /// All attributes of the group or dataset at `path`, by name. Attributes
    /// of kinds we never write (compound, references) are left out.
    pub fn attrs(&self, path: &str) -> Result<BTreeMap<String, Attr>> {
        let raw = match self.dataset(path) {
            Ok(ds) => ds.attrs(),
            Err(_) => self.group(path)?.attrs(),
        }
        .map_err(|e| self.err(&format!("attributes of '{path}'"), e))?;
        Ok(raw
            .into_iter()
            .filter_map(|(k, v)| Attr::from_h5(v).map(|a| (k, a)))
            .collect())
    }

    /// The attribute `name` of `path`; a missing one is [`Error::Invalid`].
    pub fn attr(&self, path: &str, name: &str) -> Result<Attr> {
        self.attrs(path)?
            .remove(name)
            .ok_or_else(|| self.err(&format!("'{path}'"), format!("no attribute '{name}'")))
    }

    /// A float attribute (integers exactly representable are accepted).
    pub fn attr_f64(&self, path: &str, name: &str) -> Result<f64> {
        let a = self.attr(path, name)?;
        a.as_f64().ok_or_else(|| {
            self.err(
                &format!("attribute '{name}' of '{path}'"),
                format!("{a:?} is not a number"),
            )
        })
    }

    /// A text attribute.
    pub fn attr_text(&self, path: &str, name: &str) -> Result<String> {
        match self.attr(path, name)? {
            Attr::Text(s) => Ok(s),
            a => Err(self.err(
                &format!("attribute '{name}' of '{path}'"),
                format!("{a:?} is not text"),
            )),
        }
    }

    /// Names of the sub-groups of the group at `path`, sorted.
    pub fn groups(&self, path: &str) -> Result<Vec<String>> {
        let mut names = self
            .group(path)?
            .groups()
            .map_err(|e| self.err(&format!("group '{path}' members"), e))?;
        names.sort();
        Ok(names)
    }

    /// Names of the datasets in the group at `path`, sorted.
    pub fn datasets(&self, path: &str) -> Result<Vec<String>> {
        let mut names = self
            .group(path)?
            .datasets()
            .map_err(|e| self.err(&format!("group '{path}' members"), e))?;
        names.sort();
        Ok(names)
    }
}
