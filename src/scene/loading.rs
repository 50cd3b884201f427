//! The scene's `loading:` field: one variant per loading, each holding the loading's own scene
//! type (`src/loading/<name>.rs`), to which every question is handed ([`Loading::spec`]).
//!
//! The variants hold a struct but read and write as struct variants, `Brazilian(plate_speed:
//! 1.0)`, as the format always had them: serde's derive would write a newtype variant
//! `Brazilian((plate_speed: 1.0))`, and ron's `unwrap_variant_newtypes`, which reads the short
//! form, would also unwrap every other newtype variant of the format (a study's
//! `base: Inline(Scene(…))` would no longer read). So the impls below hand the variant's fields
//! to the loading's own derived (de)serializer.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{self, EnumAccess, MapAccess, SeqAccess, VariantAccess, Visitor};
use serde::ser::{self, Impossible, SerializeStruct, SerializeStructVariant};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::loading::LoadingSpec;
use crate::loading::{brazilian, impact, kalthoff_winkler, pulse, shear, tension};

/// Declares [`Loading`] with one variant per loading, and what names a variant: its
/// [`LoadingSpec`], its name and its index for (de)serializing. Adding a loading is one line.
macro_rules! loadings {
    ($($(#[$doc:meta])* $variant:ident($spec:ty),)*) => {
        /// How the particle is loaded: one variant per loading.
        #[derive(Debug, Clone, PartialEq)]
        pub enum Loading {
            $($(#[$doc])* $variant($spec),)*
        }

        /// The variants' names, in declaration order (their index in binary formats).
        const VARIANTS: &[&str] = &[$(stringify!($variant)),*];

        impl Loading {
            /// The loading every question about this one is handed to.
            pub fn spec(&self) -> &dyn LoadingSpec {
                match self {
                    $(Loading::$variant(s) => s,)*
                }
            }

            /// The variant's index in [`VARIANTS`].
            fn index(&self) -> u32 {
                let name = match self {
                    $(Loading::$variant(_) => stringify!($variant),)*
                };
                VARIANTS.iter().position(|n| *n == name).expect("listed") as u32
            }
        }

        impl Serialize for Loading {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let index = self.index();
                let as_variant = AsStructVariant {
                    inner: s,
                    index,
                    variant: VARIANTS[index as usize],
                };
                match self {
                    $(Loading::$variant(x) => x.serialize(as_variant),)*
                }
            }
        }

        /// Reads the fields of the variant named `name`.
        fn read_variant<'de, A: VariantAccess<'de>>(
            name: &str,
            variant: A,
        ) -> Result<Loading, A::Error> {
            match name {
                $(stringify!($variant) => variant
                    .struct_variant(&[], Fields::new())
                    .map(Loading::$variant),)*
                other => Err(de::Error::unknown_variant(other, VARIANTS)),
            }
        }
    };
}

loadings! {
    /// Diametral compression between two plates.
    Brazilian(brazilian::BrazilianSpec),
    /// Uniaxial tension between two grips.
    Tension(tension::TensionSpec),
    /// An initial velocity pulse and free motion.
    Pulse(pulse::PulseSpec),
    /// A particle thrown at a rigid wall.
    Impact(impact::ImpactSpec),
    /// Shear between two plates under a constant normal force.
    Shear(shear::ShearSpec),
    /// A doubly notched plate struck between its notches (Kalthoff–Winkler).
    KalthoffWinkler(kalthoff_winkler::KalthoffWinklerSpec),
}

impl Loading {
    /// The loading's name in outputs (`brazilian`, `tension`, `pulse`, `impact`, `shear`).
    pub fn kind(&self) -> &'static str {
        self.spec().kind()
    }
    /// The speed a study sweeps and a results row reports (m/s): the plate speed of a Brazilian
    /// test, the grip speed of a tension test, the impact speed, the shear speed.
    pub fn speed(&self) -> Option<f64> {
        self.spec().speed()
    }
    /// Whether the generic `stop.force_below_peak_fraction` check applies
    /// ([`LoadingSpec::ends_on_force_drop`]).
    pub fn ends_on_force_drop(&self) -> bool {
        self.spec().ends_on_force_drop()
    }
}

impl<'de> Deserialize<'de> for Loading {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_enum("Loading", VARIANTS, LoadingVisitor)
    }
}

struct LoadingVisitor;

impl<'de> Visitor<'de> for LoadingVisitor {
    type Value = Loading;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a loading: one of {}", VARIANTS.join(", "))
    }

    fn visit_enum<A: EnumAccess<'de>>(self, data: A) -> Result<Loading, A::Error> {
        let (VariantName(name), variant) = data.variant()?;
        read_variant(&name, variant)
    }
}

/// A variant's name (or, in a binary format, its index in [`VARIANTS`]).
struct VariantName(String);

impl<'de> Deserialize<'de> for VariantName {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Name;
        impl Visitor<'_> for Name {
            type Value = VariantName;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a loading's name")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<VariantName, E> {
                Ok(VariantName(v.to_owned()))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<VariantName, E> {
                usize::try_from(v)
                    .ok()
                    .and_then(|i| VARIANTS.get(i))
                    .map(|n| VariantName((*n).to_owned()))
                    .ok_or_else(|| E::invalid_value(de::Unexpected::Unsigned(v), &self))
            }
        }
        d.deserialize_identifier(Name)
    }
}

/// Reads a struct variant's fields with the loading's own derived `Deserialize` (its defaults
/// and its refusal of unknown fields).
struct Fields<T>(PhantomData<T>);

impl<T> Fields<T> {
    fn new() -> Self {
        Fields(PhantomData)
    }
}

impl<'de, T: Deserialize<'de>> Visitor<'de> for Fields<T> {
    type Value = T;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("the loading's fields")
    }

    fn visit_map<M: MapAccess<'de>>(self, map: M) -> Result<T, M::Error> {
        T::deserialize(de::value::MapAccessDeserializer::new(map))
    }

    fn visit_seq<S: SeqAccess<'de>>(self, seq: S) -> Result<T, S::Error> {
        T::deserialize(de::value::SeqAccessDeserializer::new(seq))
    }
}

/// A serializer that writes a struct as the struct variant `variant` of `Loading`.
struct AsStructVariant<S> {
    inner: S,
    index: u32,
    variant: &'static str,
}

fn not_a_struct<E: ser::Error>() -> E {
    E::custom("a loading's scene type must be a struct")
}

/// The fields of a struct, written into the struct variant.
struct VariantFields<V>(V);

impl<V: SerializeStructVariant> SerializeStruct for VariantFields<V> {
    type Ok = V::Ok;
    type Error = V::Error;
    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), V::Error> {
        self.0.serialize_field(key, value)
    }
    fn skip_field(&mut self, key: &'static str) -> Result<(), V::Error> {
        self.0.skip_field(key)
    }
    fn end(self) -> Result<V::Ok, V::Error> {
        self.0.end()
    }
}

macro_rules! refuse {
    ($($name:ident($($arg:ty),*);)*) => {
        $(fn $name(self, $(_: $arg),*) -> Result<S::Ok, S::Error> {
            Err(not_a_struct())
        })*
    };
}

impl<S: Serializer> Serializer for AsStructVariant<S> {
    type Ok = S::Ok;
    type Error = S::Error;
    type SerializeSeq = Impossible<S::Ok, S::Error>;
    type SerializeTuple = Impossible<S::Ok, S::Error>;
    type SerializeTupleStruct = Impossible<S::Ok, S::Error>;
    type SerializeTupleVariant = Impossible<S::Ok, S::Error>;
    type SerializeMap = Impossible<S::Ok, S::Error>;
    type SerializeStruct = VariantFields<S::SerializeStructVariant>;
    type SerializeStructVariant = Impossible<S::Ok, S::Error>;

    fn serialize_struct(
        self,
        _: &'static str,
        len: usize,
    ) -> Result<Self::SerializeStruct, S::Error> {
        self.inner
            .serialize_struct_variant("Loading", self.index, self.variant, len)
            .map(VariantFields)
    }

    refuse! {
        serialize_bool(bool);
        serialize_i8(i8);
        serialize_i16(i16);
        serialize_i32(i32);
        serialize_i64(i64);
        serialize_u8(u8);
        serialize_u16(u16);
        serialize_u32(u32);
        serialize_u64(u64);
        serialize_f32(f32);
        serialize_f64(f64);
        serialize_char(char);
        serialize_str(&str);
        serialize_bytes(&[u8]);
        serialize_none();
        serialize_unit();
        serialize_unit_struct(&'static str);
        serialize_unit_variant(&'static str, u32, &'static str);
    }

    fn serialize_some<T: ?Sized + Serialize>(self, _: &T) -> Result<S::Ok, S::Error> {
        Err(not_a_struct())
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: &T,
    ) -> Result<S::Ok, S::Error> {
        Err(not_a_struct())
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<S::Ok, S::Error> {
        Err(not_a_struct())
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, S::Error> {
        Err(not_a_struct())
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, S::Error> {
        Err(not_a_struct())
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, S::Error> {
        Err(not_a_struct())
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, S::Error> {
        Err(not_a_struct())
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, S::Error> {
        Err(not_a_struct())
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, S::Error> {
        Err(not_a_struct())
    }
}
