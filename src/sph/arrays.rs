//! Per-particle arrays declared once. `particle_arrays!` turns a list of
//! fields into a structure of arrays and everything that must touch every
//! field: copying, resizing, the space-filling-curve permutation, the
//! whole-particle records that migration and halo exchange move between
//! processes, and, for a `checkpointed` structure, the checkpoint datasets
//! and their restore. Adding a field is one line in the declaration.

use crate::io::{Field, OwnedColumn, OwnedField};
use rayon::prelude::*;

/// What a per-particle value is to the storage: a zero, a number of
/// 64-bit words that carry it between processes bit for bit, and a
/// checkpoint column.
pub trait Element: Copy {
    const WORDS: usize;
    const ZERO: Self;
    fn put(self, out: &mut Vec<u64>);
    fn get(w: &[u64]) -> Self;
    /// The checkpoint column named `name` holding `v`.
    fn field<'a>(name: &'a str, v: &'a [Self]) -> Field<'a>;
    /// The values of a checkpoint column, refused if of another type or width.
    fn column(f: &OwnedField) -> Result<Vec<Self>, String>;
}

fn mismatch(f: &OwnedField, what: &str) -> String {
    format!("field {} is not {what}", f.name)
}

impl Element for f64 {
    const WORDS: usize = 1;
    const ZERO: Self = 0.0;
    fn put(self, out: &mut Vec<u64>) {
        out.push(self.to_bits());
    }
    fn get(w: &[u64]) -> Self {
        f64::from_bits(w[0])
    }
    fn field<'a>(name: &'a str, v: &'a [Self]) -> Field<'a> {
        Field::f64(name, v, 1)
    }
    fn column(f: &OwnedField) -> Result<Vec<Self>, String> {
        match &f.column {
            OwnedColumn::F64 { data, width: 1 } => Ok(data.clone()),
            _ => Err(mismatch(f, "f64 with 1 component")),
        }
    }
}

impl Element for u64 {
    const WORDS: usize = 1;
    const ZERO: Self = 0;
    fn put(self, out: &mut Vec<u64>) {
        out.push(self);
    }
    fn get(w: &[u64]) -> Self {
        w[0]
    }
    fn field<'a>(name: &'a str, v: &'a [Self]) -> Field<'a> {
        Field::u64(name, v)
    }
    fn column(f: &OwnedField) -> Result<Vec<Self>, String> {
        match &f.column {
            OwnedColumn::U64(d) => Ok(d.clone()),
            _ => Err(mismatch(f, "u64")),
        }
    }
}

impl Element for u32 {
    const WORDS: usize = 1;
    const ZERO: Self = 0;
    fn put(self, out: &mut Vec<u64>) {
        out.push(u64::from(self));
    }
    fn get(w: &[u64]) -> Self {
        w[0] as u32
    }
    fn field<'a>(name: &'a str, v: &'a [Self]) -> Field<'a> {
        Field::u32(name, v)
    }
    fn column(f: &OwnedField) -> Result<Vec<Self>, String> {
        match &f.column {
            OwnedColumn::U32(d) => Ok(d.clone()),
            _ => Err(mismatch(f, "u32")),
        }
    }
}

impl<const D: usize> Element for [f64; D] {
    const WORDS: usize = D;
    const ZERO: Self = [0.0; D];
    fn put(self, out: &mut Vec<u64>) {
        out.extend(self.iter().map(|x| x.to_bits()));
    }
    fn get(w: &[u64]) -> Self {
        std::array::from_fn(|a| f64::from_bits(w[a]))
    }
    fn field<'a>(name: &'a str, v: &'a [Self]) -> Field<'a> {
        Field::f64(name, v.as_flattened(), D)
    }
    fn column(f: &OwnedField) -> Result<Vec<Self>, String> {
        match &f.column {
            OwnedColumn::F64 { data, width } if *width == D => {
                Ok(data.chunks_exact(D).map(|v| std::array::from_fn(|a| v[a])).collect())
            }
            _ => Err(mismatch(f, &format!("f64 with {D} components"))),
        }
    }
}

/// A per-particle field a physics module declares
/// (`physics::Module::columns`): the engine stores, reorders, exchanges
/// and checkpoints it, and a scene without the module holds none of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColumnSpec {
    /// Its name in the module's code, `ejecta check` and `--stats`.
    pub name: &'static str,
    /// Its checkpoint dataset.
    pub dataset: &'static str,
    /// Components (f64) per particle.
    pub width: usize,
    /// The value a new particle starts with.
    pub initial: f64,
    /// Its SI unit.
    pub unit: &'static str,
    /// Whether snapshots hold it, as a dataset named as in checkpoints.
    pub snapshot: bool,
    /// For a field the integrator evolves, the declared field that holds
    /// its time derivative: kicked with the velocities, and predicted into
    /// the field of the same name that `Derived` then holds.
    pub rate: Option<&'static str>,
    /// What reflection across a mirror plane does to it.
    pub parity: Parity,
}

/// How a field's components change when its particle is reflected across
/// mirror planes (a particle that drifted through one, or the image a
/// neighbour sees), named by the bit mask of the reflected axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Parity {
    /// Unchanged: a scalar, or components that hold no direction.
    Even,
    /// Component k is T_ab of a symmetric tensor, (a, b) the k-th pair:
    /// it changes sign where exactly one of a and b is reflected.
    Tensor(&'static [(u8, u8)]),
}

impl Parity {
    /// Whether component `k` changes sign under the reflection `mask`.
    #[inline(always)]
    pub fn flips(&self, k: usize, mask: u32) -> bool {
        match self {
            Parity::Even => false,
            Parity::Tensor(pairs) => {
                let (a, b) = pairs[k];
                ((mask >> a) ^ (mask >> b)) & 1 == 1
            }
        }
    }

    /// `row` reflected by `mask`.
    #[inline]
    pub fn reflect(&self, mask: u32, row: &mut [f64]) {
        if mask == 0 || *self == Parity::Even {
            return;
        }
        for (k, x) in row.iter_mut().enumerate() {
            if self.flips(k, mask) {
                *x = -*x;
            }
        }
    }
}

impl ColumnSpec {
    /// Bytes per particle.
    pub fn bytes(&self) -> usize {
        self.width * std::mem::size_of::<f64>()
    }

    /// Bytes per particle the field takes in `State` and `Derived`
    /// together: twice its own for an evolved field, which `Derived`
    /// holds predicted.
    pub fn held_bytes(&self) -> usize {
        self.bytes() * (1 + usize::from(self.rate.is_some()))
    }

    /// The twin `Derived` holds of an evolved field: its predicted value.
    pub fn predicted(&self) -> Option<ColumnSpec> {
        self.rate.map(|_| ColumnSpec { rate: None, ..*self })
    }
}

#[derive(Debug, PartialEq)]
struct Column {
    spec: ColumnSpec,
    data: Vec<f64>,
}

impl Clone for Column {
    fn clone(&self) -> Self {
        Column {
            spec: self.spec,
            data: self.data.clone(),
        }
    }

    fn clone_from(&mut self, other: &Self) {
        self.spec = other.spec;
        self.data.clone_from(&other.data);
    }
}

/// The module-declared fields of a particle structure, in declaration
/// order: what whole-particle operations do to the declared fields they
/// do to these, after them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Columns(Vec<Column>);

impl Columns {
    /// Adds the field `spec` at `n` particles of its initial value, unless held.
    pub fn declare(&mut self, spec: ColumnSpec, n: usize) {
        if !self.0.iter().any(|c| c.spec.name == spec.name) {
            let data = vec![spec.initial; n * spec.width];
            self.0.push(Column { spec, data });
        }
    }

    fn find(&self, name: &str) -> Option<&Column> {
        self.0.iter().find(|c| c.spec.name == name)
    }

    /// Whether the field `name` is declared.
    pub fn has(&self, name: &str) -> bool {
        self.find(name).is_some()
    }

    /// The values of the field `name`, `width` per particle. A module
    /// reads only the fields it declared, which `declare` put here.
    pub fn get(&self, name: &str) -> &[f64] {
        match self.find(name) {
            Some(c) => &c.data,
            None => panic!("no particle field `{name}` declared"),
        }
    }

    /// The values of the field `name`, to update.
    pub fn get_mut(&mut self, name: &str) -> &mut [f64] {
        match self.0.iter_mut().find(|c| c.spec.name == name) {
            Some(c) => &mut c.data,
            None => panic!("no particle field `{name}` declared"),
        }
    }

    /// Two distinct fields, to update.
    pub fn two_mut(&mut self, name: &str, other: &str) -> (&mut [f64], &mut [f64]) {
        let at = |n: &str| self.0.iter().position(|c| c.spec.name == n);
        match (at(name), at(other)) {
            (Some(a), Some(b)) if a != b => {
                let (lo, hi) = self.0.split_at_mut(a.max(b));
                let (first, second) = (&mut lo[a.min(b)], &mut hi[0]);
                if a < b {
                    (&mut first.data, &mut second.data)
                } else {
                    (&mut second.data, &mut first.data)
                }
            }
            _ => panic!("no distinct particle fields `{name}` and `{other}` declared"),
        }
    }

    /// The evolved fields advanced by their rates over `dt` (a kick).
    pub fn kick(&mut self, dt: f64) {
        for spec in self.evolved() {
            let (x, rate) = self.two_mut(spec.name, spec.rate.expect("evolved"));
            (x, &rate[..]).into_par_iter().for_each(|(x, r)| *x += r * dt);
        }
    }

    /// The evolved fields advanced by their rates over `dt`, written into
    /// the fields of the same name of `out` (a prediction).
    pub fn predict_into(&self, out: &mut Columns, dt: f64) {
        for spec in self.evolved() {
            let (x, rate) = (self.get(spec.name), self.get(spec.rate.expect("evolved")));
            (out.get_mut(spec.name), x, rate)
                .into_par_iter()
                .for_each(|(p, x, r)| *p = x + r * dt);
        }
    }

    /// Whether any field changes under a reflection.
    pub fn has_parity(&self) -> bool {
        self.0.iter().any(|c| c.spec.parity != Parity::Even)
    }

    /// Particle `i`'s fields reflected across the mirror axes of `mask`.
    pub fn reflect(&mut self, i: usize, mask: u32) {
        for c in &mut self.0 {
            let w = c.spec.width;
            c.spec.parity.reflect(mask, &mut c.data[i * w..(i + 1) * w]);
        }
    }

    fn evolved(&self) -> Vec<ColumnSpec> {
        self.0.iter().map(|c| c.spec).filter(|s| s.rate.is_some()).collect()
    }

    /// The same fields, with no particle.
    pub fn empty_like(&self) -> Self {
        Columns(
            self.0
                .iter()
                .map(|c| Column {
                    spec: c.spec,
                    data: Vec::new(),
                })
                .collect(),
        )
    }

    pub fn resize(&mut self, n: usize) {
        for c in &mut self.0 {
            c.data.resize(n * c.spec.width, 0.0);
        }
    }

    pub fn permute(&mut self, order: &[u32]) {
        for c in &mut self.0 {
            let w = c.spec.width;
            let mut new = Vec::with_capacity(order.len() * w);
            for &i in order {
                new.extend_from_slice(&c.data[i as usize * w..(i as usize + 1) * w]);
            }
            c.data = new;
        }
    }

    pub fn held_bytes(&self, name: &str) -> Option<usize> {
        self.find(name).map(|c| c.data.capacity() * std::mem::size_of::<f64>())
    }

    pub fn total_held_bytes(&self) -> usize {
        self.0
            .iter()
            .map(|c| c.data.capacity() * std::mem::size_of::<f64>())
            .sum()
    }

    pub fn record_words(&self) -> usize {
        self.0.iter().map(|c| c.spec.width).sum()
    }

    pub fn push_record(&self, i: usize, out: &mut Vec<u64>) {
        for c in &self.0 {
            let w = c.spec.width;
            out.extend(c.data[i * w..(i + 1) * w].iter().map(|x| x.to_bits()));
        }
    }

    /// Appends one particle from the start of `r`; the words it took.
    pub fn push_from(&mut self, r: &[u64]) -> usize {
        let mut at = 0;
        for c in &mut self.0 {
            let w = c.spec.width;
            c.data.extend(r[at..at + w].iter().map(|&b| f64::from_bits(b)));
            at += w;
        }
        at
    }

    pub fn append_range(&mut self, other: &Self, range: std::ops::Range<usize>) {
        for (c, o) in self.0.iter_mut().zip(&other.0) {
            let w = c.spec.width;
            c.data.extend_from_slice(&o.data[range.start * w..range.end * w]);
        }
    }

    /// Each field as its checkpoint dataset.
    pub fn checkpoint_fields(&self) -> impl Iterator<Item = Field<'_>> {
        self.0.iter().map(|c| Field::f64(c.spec.dataset, &c.data, c.spec.width))
    }

    /// The fields `specs` from the datasets of `c`.
    pub fn from_checkpoint(c: &crate::io::Checkpoint, specs: &[ColumnSpec]) -> Result<Self, String> {
        let read = |spec: &ColumnSpec| {
            let f = c.particle_field(spec.dataset)?;
            match &f.column {
                OwnedColumn::F64 { data, width } if *width == spec.width => Ok(Column {
                    spec: *spec,
                    data: data.clone(),
                }),
                _ => Err(mismatch(f, &format!("f64 with {} components", spec.width))),
            }
        };
        Ok(Columns(specs.iter().map(read).collect::<Result<_, String>>()?))
    }
}

/// Reorders `v`: element `k` becomes the old element `order[k]`.
pub fn permuted<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
    let new: Vec<T> = order.iter().map(|&i| v[i as usize]).collect();
    *v = new;
}

/// Declares `pub struct NAME<const D: usize>` with one `Vec` per field, the
/// element types among `u64`, `u32`, `f64` and `[f64; D]`, and after
/// `; modules` the name of a [`Columns`] member for the fields physics
/// modules declare. With `checkpointed`, every field names its checkpoint
/// dataset after `=>`.
macro_rules! particle_arrays {
    (
        $(#[$meta:meta])*
        checkpointed struct $t:ident {
            $( $(#[$fmeta:meta])* $f:ident: $elem:ty => $dataset:literal, )+
            $( ; $(#[$cmeta:meta])* modules $cols:ident )?
        }
    ) => {
        particle_arrays! {
            $(#[$meta])* struct $t {
                $( $(#[$fmeta])* $f: $elem, )+
                $( ; $(#[$cmeta])* modules $cols )?
            }
        }

        impl<const D: usize> $t<D> {
            /// Every field as its checkpoint dataset, in declaration order.
            pub fn checkpoint_fields(&self) -> Vec<$crate::io::Field<'_>> {
                let fields = vec![$( $crate::sph::arrays::Element::field($dataset, &self.$f), )+];
                $( let fields = fields.into_iter().chain(self.$cols.checkpoint_fields()).collect(); )?
                fields
            }

            /// The fields stored in the datasets of `c`, the modules' ones
            /// those of `columns`.
            pub fn from_checkpoint(
                c: &$crate::io::Checkpoint,
                $( $cols: &[$crate::sph::arrays::ColumnSpec], )?
            ) -> Result<Self, String> {
                Ok(Self {
                    $( $f: $crate::sph::arrays::Element::column(c.particle_field($dataset)?)?, )+
                    $( $cols: $crate::sph::arrays::Columns::from_checkpoint(c, $cols)?, )?
                })
            }
        }
    };
    (
        $(#[$meta:meta])*
        struct $t:ident {
            $( $(#[$fmeta:meta])* $f:ident: $elem:ty, )+
            $( ; $(#[$cmeta:meta])* modules $cols:ident )?
        }
    ) => {
        $(#[$meta])*
        pub struct $t<const D: usize> {
            $( $(#[$fmeta])* pub $f: Vec<$elem>, )+
            $( $(#[$cmeta])* pub $cols: $crate::sph::arrays::Columns, )?
        }

        impl<const D: usize> $t<D> {
            /// Becomes a copy of `other`, reusing its own allocations.
            pub fn copy_from(&mut self, other: &Self) {
                $( self.$f.clone_from(&other.$f); )+
                $( self.$cols.clone_from(&other.$cols); )?
            }

            /// Every array at length `n`, new elements zero.
            pub fn resize(&mut self, n: usize) {
                $( self.$f.resize(n, <$elem as $crate::sph::arrays::Element>::ZERO); )+
                $( self.$cols.resize(n); )?
            }

            /// Reorders every array: element `k` becomes the old element `order[k]`.
            pub fn permute(&mut self, order: &[u32]) {
                $( $crate::sph::arrays::permuted(&mut self.$f, order); )+
                $( self.$cols.permute(order); )?
            }

            /// Bytes per particle of the declared field `name`, if this
            /// structure declares it.
            pub fn field_size(name: &str) -> Option<usize> {
                match name {
                    $( stringify!($f) => Some(std::mem::size_of::<$elem>()), )+
                    _ => None,
                }
            }

            /// Bytes per particle of all the declared fields.
            pub fn particle_bytes() -> usize {
                0 $( + std::mem::size_of::<$elem>() )+
            }

            /// Bytes the field `name` holds now (its allocation), if held.
            pub fn held_bytes(&self, name: &str) -> Option<usize> {
                match name {
                    $( stringify!($f) => Some(self.$f.capacity() * std::mem::size_of::<$elem>()), )+
                    _ => None $( .or(self.$cols.held_bytes(name)) )?,
                }
            }

            /// Bytes all the fields hold now.
            pub fn total_held_bytes(&self) -> usize {
                0 $( + self.$f.capacity() * std::mem::size_of::<$elem>() )+
                    $( + self.$cols.total_held_bytes() )?
            }

            /// Words per particle in `push_record`.
            pub fn record_words(&self) -> usize {
                0 $( + <$elem as $crate::sph::arrays::Element>::WORDS )+
                    $( + self.$cols.record_words() )?
            }

            /// Appends particle `i`'s fields to `out`.
            pub fn push_record(&self, i: usize, out: &mut Vec<u64>) {
                $( $crate::sph::arrays::Element::put(self.$f[i], out); )+
                $( self.$cols.push_record(i, out); )?
            }

            /// Appends the particles stored in `words` (whole records).
            pub fn append_records(&mut self, words: &[u64]) {
                let n = self.record_words();
                for r in words.chunks_exact(n) {
                    let mut at = 0;
                    $(
                        self.$f.push(<$elem as $crate::sph::arrays::Element>::get(&r[at..]));
                        at += <$elem as $crate::sph::arrays::Element>::WORDS;
                    )+
                    $( at += self.$cols.push_from(&r[at..]); )?
                    debug_assert_eq!(at, n);
                }
            }

            /// Appends particles `range` of `other`, which holds the same fields.
            pub fn append_range(&mut self, other: &Self, range: std::ops::Range<usize>) {
                $( self.$f.extend_from_slice(&other.$f[range.clone()]); )+
                $( self.$cols.append_range(&other.$cols, range); )?
            }

            /// The same fields, with no particle.
            pub fn empty_like(&self) -> Self {
                Self {
                    $( $f: Vec::new(), )+
                    $( $cols: self.$cols.empty_like(), )?
                }
            }

            /// Particles `range` as a structure of their own.
            pub fn select(&self, range: std::ops::Range<usize>) -> Self {
                let mut out = self.empty_like();
                out.append_range(self, range);
                out
            }
        }
    };
}

pub(crate) use particle_arrays;
