//! Finds the first NaN or infinite number anywhere in a serializable value and
//! names its place (`bodies[2].pose.xyz[1]`, `tasks[0] Move.to.rpy[2]`), so
//! every file format can refuse non-finite input with the field it sits in,
//! before anything runs. Written as a serde `Serializer` that only walks:
//! one generic check instead of a hand-written list per struct, which would
//! silently miss fields added later.

use serde::ser::{self, Serialize};
use std::fmt;

/// The place of the first non-finite `f32`/`f64` in `value` (`None`: all finite).
pub fn first_non_finite<T: Serialize + ?Sized>(value: &T) -> Option<String> {
    let mut w = Walker {
        path: Vec::new(),
        found: None,
    };
    // The walker's only error is "found": the place is in `w.found`.
    let _ = value.serialize(&mut w);
    w.found
}

/// A found non-finite number (stops the walk).
#[derive(Debug)]
struct Found;

impl fmt::Display for Found {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("non-finite number")
    }
}
impl std::error::Error for Found {}
impl ser::Error for Found {
    fn custom<T: fmt::Display>(_: T) -> Self {
        Found
    }
}

struct Walker {
    path: Vec<String>,
    found: Option<String>,
}

impl Walker {
    fn place(&self) -> String {
        let mut s = String::new();
        for p in &self.path {
            if !s.is_empty() && !p.starts_with('[') && !p.starts_with(' ') {
                s.push('.');
            }
            s.push_str(p);
        }
        s
    }
    fn float(&mut self, v: f64) -> Result<(), Found> {
        if v.is_finite() {
            Ok(())
        } else {
            self.found = Some(self.place());
            Err(Found)
        }
    }
    fn nested<T: Serialize + ?Sized>(&mut self, seg: String, v: &T) -> Result<(), Found> {
        self.path.push(seg);
        let r = v.serialize(&mut *self);
        self.path.pop();
        r
    }
}

/// Compound values: sequences count their elements, structs name their fields.
struct Compound<'a> {
    w: &'a mut Walker,
    index: usize,
    /// The variant's segment pushed for struct/tuple variants (popped at the end).
    variant: bool,
    /// The key of the map entry being serialized.
    key: Option<String>,
}

impl Compound<'_> {
    fn element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Found> {
        let i = self.index;
        self.index += 1;
        self.w.nested(format!("[{i}]"), v)
    }
    fn end(self) -> Result<(), Found> {
        if self.variant {
            self.w.path.pop();
        }
        Ok(())
    }
}

macro_rules! ok_scalars {
    ($($f:ident: $t:ty),*) => {
        $(fn $f(self, _: $t) -> Result<(), Found> { Ok(()) })*
    };
}

impl<'a> ser::Serializer for &'a mut Walker {
    type Ok = ();
    type Error = Found;
    type SerializeSeq = Compound<'a>;
    type SerializeTuple = Compound<'a>;
    type SerializeTupleStruct = Compound<'a>;
    type SerializeTupleVariant = Compound<'a>;
    type SerializeMap = Compound<'a>;
    type SerializeStruct = Compound<'a>;
    type SerializeStructVariant = Compound<'a>;

    ok_scalars!(serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32,
        serialize_i64: i64, serialize_u8: u8, serialize_u16: u16, serialize_u32: u32,
        serialize_u64: u64, serialize_char: char, serialize_str: &str, serialize_bytes: &[u8]);

    fn serialize_f32(self, v: f32) -> Result<(), Found> {
        self.float(v as f64)
    }
    fn serialize_f64(self, v: f64) -> Result<(), Found> {
        self.float(v)
    }
    fn serialize_none(self) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<(), Found> {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<(), Found> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        v: &T,
    ) -> Result<(), Found> {
        self.nested(format!(" {variant}"), v)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Compound<'a>, Found> {
        Ok(Compound {
            w: self,
            index: 0,
            variant: false,
            key: None,
        })
    }
    fn serialize_tuple(self, len: usize) -> Result<Compound<'a>, Found> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_struct(self, _: &'static str, len: usize) -> Result<Compound<'a>, Found> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Compound<'a>, Found> {
        self.path.push(format!(" {variant}"));
        Ok(Compound {
            w: self,
            index: 0,
            variant: true,
            key: None,
        })
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Compound<'a>, Found> {
        self.serialize_seq(None)
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Compound<'a>, Found> {
        self.serialize_seq(None)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Compound<'a>, Found> {
        self.serialize_tuple_variant("", 0, variant, 0)
    }
}

impl ser::SerializeSeq for Compound<'_> {
    type Ok = ();
    type Error = Found;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Found> {
        self.element(v)
    }
    fn end(self) -> Result<(), Found> {
        Compound::end(self)
    }
}

impl ser::SerializeTuple for Compound<'_> {
    type Ok = ();
    type Error = Found;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Found> {
        self.element(v)
    }
    fn end(self) -> Result<(), Found> {
        Compound::end(self)
    }
}

impl ser::SerializeTupleStruct for Compound<'_> {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Found> {
        self.element(v)
    }
    fn end(self) -> Result<(), Found> {
        Compound::end(self)
    }
}

impl ser::SerializeTupleVariant for Compound<'_> {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Found> {
        self.element(v)
    }
    fn end(self) -> Result<(), Found> {
        Compound::end(self)
    }
}

/// Map keys are written into the place as `[key]` (strings unquoted).
struct KeyText(Option<String>);

impl ser::SerializeMap for Compound<'_> {
    type Ok = ();
    type Error = Found;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, k: &T) -> Result<(), Found> {
        let mut kt = KeyText(None);
        let _ = k.serialize(&mut kt);
        self.key = kt.0;
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Found> {
        let seg = match self.key.take() {
            Some(k) => format!("[{k:?}]"),
            None => format!("[{}]", self.index),
        };
        self.index += 1;
        self.w.nested(seg, v)
    }
    fn end(self) -> Result<(), Found> {
        Compound::end(self)
    }
}

impl ser::SerializeStruct for Compound<'_> {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        name: &'static str,
        v: &T,
    ) -> Result<(), Found> {
        self.w.nested(name.to_string(), v)
    }
    fn end(self) -> Result<(), Found> {
        Compound::end(self)
    }
}

impl ser::SerializeStructVariant for Compound<'_> {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        name: &'static str,
        v: &T,
    ) -> Result<(), Found> {
        self.w.nested(name.to_string(), v)
    }
    fn end(self) -> Result<(), Found> {
        Compound::end(self)
    }
}

/// Captures a map key as text (strings and numbers; other keys stay unnamed).
impl ser::Serializer for &mut KeyText {
    type Ok = ();
    type Error = Found;
    type SerializeSeq = ser::Impossible<(), Found>;
    type SerializeTuple = ser::Impossible<(), Found>;
    type SerializeTupleStruct = ser::Impossible<(), Found>;
    type SerializeTupleVariant = ser::Impossible<(), Found>;
    type SerializeMap = ser::Impossible<(), Found>;
    type SerializeStruct = ser::Impossible<(), Found>;
    type SerializeStructVariant = ser::Impossible<(), Found>;

    fn serialize_str(self, v: &str) -> Result<(), Found> {
        self.0 = Some(v.to_string());
        Ok(())
    }
    fn serialize_u64(self, v: u64) -> Result<(), Found> {
        self.0 = Some(v.to_string());
        Ok(())
    }
    fn serialize_i64(self, v: i64) -> Result<(), Found> {
        self.0 = Some(v.to_string());
        Ok(())
    }
    ok_scalars!(serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32,
        serialize_u8: u8, serialize_u16: u16, serialize_u32: u32, serialize_char: char,
        serialize_bytes: &[u8], serialize_f32: f32, serialize_f64: f64);
    fn serialize_none(self) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<(), Found> {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, v: &'static str) -> Result<(), Found> {
        self.0 = Some(v.to_string());
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<(), Found> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, Found> {
        Err(Found)
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, Found> {
        Err(Found)
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, Found> {
        Err(Found)
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, Found> {
        Err(Found)
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, Found> {
        Err(Found)
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self::SerializeStruct, Found> {
        Err(Found)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, Found> {
        Err(Found)
    }
}

#[cfg(test)]
mod tests {
    use super::first_non_finite;
    use serde::Serialize;
    use std::collections::BTreeMap;

    #[derive(Serialize)]
    struct Pose {
        xyz: [f64; 3],
    }
    #[derive(Serialize)]
    enum Task {
        Move { to: Pose },
        Wait(f64),
        Open,
    }
    #[derive(Serialize)]
    struct Scene {
        bodies: Vec<Pose>,
        tasks: Vec<Task>,
        joints: BTreeMap<String, Vec<f64>>,
        gravity: Option<[f64; 3]>,
    }

    #[test]
    fn names_the_place_of_the_first_non_finite_number() {
        let mut s = Scene {
            bodies: vec![
                Pose { xyz: [0.0; 3] },
                Pose {
                    xyz: [0.0, 1.0, 2.0],
                },
            ],
            tasks: vec![
                Task::Open,
                Task::Wait(1.0),
                Task::Move {
                    to: Pose { xyz: [0.0; 3] },
                },
            ],
            joints: BTreeMap::from([("thumb".to_string(), vec![0.1, 0.2])]),
            gravity: Some([0.0, 0.0, -981.0]),
        };
        assert_eq!(first_non_finite(&s), None);
        s.gravity = Some([0.0, f64::NEG_INFINITY, 0.0]);
        assert_eq!(first_non_finite(&s).as_deref(), Some("gravity[1]"));
        s.gravity = None;
        s.joints.insert("thumb".into(), vec![0.1, f64::NAN]);
        assert_eq!(
            first_non_finite(&s).as_deref(),
            Some("joints[\"thumb\"][1]")
        );
        s.joints.clear();
        s.tasks[2] = Task::Move {
            to: Pose {
                xyz: [0.0, 0.0, f64::NAN],
            },
        };
        assert_eq!(
            first_non_finite(&s).as_deref(),
            Some("tasks[2] Move.to.xyz[2]")
        );
        s.tasks[1] = Task::Wait(f64::INFINITY);
        assert_eq!(first_non_finite(&s).as_deref(), Some("tasks[1] Wait"));
        s.bodies[1].xyz[0] = f64::NAN;
        assert_eq!(first_non_finite(&s).as_deref(), Some("bodies[1].xyz[0]"));
    }
}
