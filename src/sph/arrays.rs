//! Per-particle arrays declared once. `particle_arrays!` turns a list of
//! fields into a structure of arrays and everything that must touch every
//! field: copying, resizing, the space-filling-curve permutation, the
//! whole-particle records that migration and halo exchange move between
//! processes, and, for a `checkpointed` structure, the checkpoint datasets
//! and their restore. Adding a field is one line in the declaration.

use crate::io::{Field, OwnedColumn, OwnedField};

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

/// Reorders `v`: element `k` becomes the old element `order[k]`.
pub fn permuted<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
    let new: Vec<T> = order.iter().map(|&i| v[i as usize]).collect();
    *v = new;
}

/// Declares `pub struct NAME<const D: usize>` with one `Vec` per field, the
/// element types among `u64`, `u32`, `f64` and `[f64; D]`. With
/// `checkpointed`, every field names its checkpoint dataset after `=>`.
macro_rules! particle_arrays {
    (
        $(#[$meta:meta])*
        checkpointed struct $t:ident {
            $( $(#[$fmeta:meta])* $f:ident: $elem:ty => $dataset:literal, )+
        }
    ) => {
        particle_arrays! { $(#[$meta])* struct $t { $( $(#[$fmeta])* $f: $elem, )+ } }

        impl<const D: usize> $t<D> {
            /// Every field as its checkpoint dataset, in declaration order.
            pub fn checkpoint_fields(&self) -> Vec<$crate::io::Field<'_>> {
                vec![$( $crate::sph::arrays::Element::field($dataset, &self.$f), )+]
            }

            /// The fields stored in the datasets of `c`.
            pub fn from_checkpoint(c: &$crate::io::Checkpoint) -> Result<Self, String> {
                Ok(Self {
                    $( $f: $crate::sph::arrays::Element::column(c.particle_field($dataset)?)?, )+
                })
            }
        }
    };
    (
        $(#[$meta:meta])*
        struct $t:ident {
            $( $(#[$fmeta:meta])* $f:ident: $elem:ty, )+
        }
    ) => {
        $(#[$meta])*
        pub struct $t<const D: usize> {
            $( $(#[$fmeta])* pub $f: Vec<$elem>, )+
        }

        impl<const D: usize> $t<D> {
            /// Becomes a copy of `other`, reusing its own allocations.
            pub fn copy_from(&mut self, other: &Self) {
                $( self.$f.clone_from(&other.$f); )+
            }

            /// Every array at length `n`, new elements zero.
            pub fn resize(&mut self, n: usize) {
                $( self.$f.resize(n, <$elem as $crate::sph::arrays::Element>::ZERO); )+
            }

            /// Reorders every array: element `k` becomes the old element `order[k]`.
            pub fn permute(&mut self, order: &[u32]) {
                $( $crate::sph::arrays::permuted(&mut self.$f, order); )+
            }

            /// Bytes per particle of the field `name`, if this structure declares it.
            pub fn field_size(name: &str) -> Option<usize> {
                match name {
                    $( stringify!($f) => Some(std::mem::size_of::<$elem>()), )+
                    _ => None,
                }
            }

            /// Bytes per particle of all the fields.
            pub fn particle_bytes() -> usize {
                0 $( + std::mem::size_of::<$elem>() )+
            }

            /// Bytes the field `name` holds now (its allocation), if declared.
            pub fn held_bytes(&self, name: &str) -> Option<usize> {
                match name {
                    $( stringify!($f) => Some(self.$f.capacity() * std::mem::size_of::<$elem>()), )+
                    _ => None,
                }
            }

            /// Bytes all the fields hold now.
            pub fn total_held_bytes(&self) -> usize {
                0 $( + self.$f.capacity() * std::mem::size_of::<$elem>() )+
            }

            /// Words per particle in `push_record`.
            pub fn record_words() -> usize {
                0 $( + <$elem as $crate::sph::arrays::Element>::WORDS )+
            }

            /// Appends particle `i`'s fields to `out`.
            pub fn push_record(&self, i: usize, out: &mut Vec<u64>) {
                $( $crate::sph::arrays::Element::put(self.$f[i], out); )+
            }

            /// Appends the particles stored in `words` (whole records).
            pub fn append_records(&mut self, words: &[u64]) {
                let n = Self::record_words();
                for r in words.chunks_exact(n) {
                    let mut at = 0;
                    $(
                        self.$f.push(<$elem as $crate::sph::arrays::Element>::get(&r[at..]));
                        at += <$elem as $crate::sph::arrays::Element>::WORDS;
                    )+
                    debug_assert_eq!(at, n);
                }
            }

            /// Appends particles `range` of `other`.
            pub fn append_range(&mut self, other: &Self, range: std::ops::Range<usize>) {
                $( self.$f.extend_from_slice(&other.$f[range.clone()]); )+
            }

            /// Particles `range` as a structure of their own.
            pub fn select(&self, range: std::ops::Range<usize>) -> Self {
                let mut out = Self::default();
                out.append_range(self, range);
                out
            }
        }
    };
}

pub(crate) use particle_arrays;
