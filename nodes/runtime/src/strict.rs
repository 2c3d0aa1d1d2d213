//! Strict CDR decoding: a sample decodes as `T` only if nothing but CDR padding follows it.
//!
//! CDR carries no type information, so the bytes of another type often decode as the
//! expected one: a `geometry_msgs/Twist` (48 bytes) read as a `rosgraph_msgs/Clock`
//! (8 bytes) is a clock with 40 bytes left over. [`Strict`] reads `T` and then the rest:
//! at most 3 zero bytes (the padding an RTPS writer adds to reach a multiple of 4) are
//! allowed; anything more is an error, so such a sample is dropped as undecodable.
//! Impossible lengths (a sequence or string longer than the sample) already fail in the
//! CDR decoder, before any allocation of that size.

use serde::de::{self, DeserializeOwned, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::fmt;
use std::marker::PhantomData;

/// `T`, decoded with no trailing bytes but padding. Serializes as `T`.
#[derive(Debug, Clone, PartialEq)]
pub struct Strict<T>(pub T);

impl<T: Serialize> Serialize for Strict<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(s)
    }
}

impl<'de, T: DeserializeOwned> Deserialize<'de> for Strict<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: DeserializeOwned> Visitor<'de> for V<T> {
            type Value = Strict<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a message and at most 3 bytes of padding")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Strict<T>, A::Error> {
                let msg: T = seq
                    .next_element()?
                    .ok_or_else(|| de::Error::custom("empty sample"))?;
                seq.next_element::<Trailer>()?;
                Ok(Strict(msg))
            }
        }
        // CDR reads a tuple as its elements one after the other, with no header.
        d.deserialize_tuple(2, V(PhantomData))
    }
}

/// What follows a message: nothing, or padding.
struct Trailer;

/// More than 3 bytes, or a non-zero byte, after a message.
const MAX_PADDING: usize = 3;

impl<'de> Deserialize<'de> for Trailer {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Trailer;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("the end of the sample")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Trailer, A::Error> {
                for i in 0..=MAX_PADDING {
                    match seq.next_element::<u8>() {
                        // The end of the sample: what is wanted.
                        Err(_) | Ok(None) => return Ok(Trailer),
                        Ok(Some(0)) if i < MAX_PADDING => {}
                        Ok(Some(b)) => {
                            return Err(de::Error::custom(format!(
                                "trailing bytes after the message (byte {} after it is {b:#04x}): \
                                 another type, or a corrupt sample",
                                i + 1
                            )))
                        }
                    }
                }
                Ok(Trailer)
            }
        }
        d.deserialize_tuple(MAX_PADDING + 1, V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use eslas_msgs::geometry_msgs::{Twist, Vector3};
    use eslas_msgs::rosgraph_msgs::Clock;
    use eslas_msgs::std_msgs::Header;
    use eslas_msgs::{Perception, PerceptionTuple};

    fn cdr<T: Serialize>(m: &T) -> Vec<u8> {
        cdr_encoding::to_vec::<T, byteorder::LittleEndian>(m).expect("encode")
    }

    fn strict<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
        cdr_encoding::from_bytes::<Strict<T>, byteorder::LittleEndian>(bytes)
            .map(|(s, _)| s.0)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn exact_and_padded_samples_decode_trailing_bytes_do_not() {
        let p = Perception {
            tick: 7,
            tuples: vec![PerceptionTuple::new("goal", "angle", 0.25)],
            ..Default::default()
        };
        let mut bytes = cdr(&p);
        assert_eq!(strict::<Perception>(&bytes), Ok(p.clone()));
        // A string ending a message leaves the writer to pad to a multiple of 4.
        let h = Header {
            frame_id: "map".into(),
            ..Default::default()
        };
        let mut hb = cdr(&h);
        hb.extend([0, 0, 0]);
        assert_eq!(strict::<Header>(&hb), Ok(h));
        hb.push(0);
        assert!(strict::<Header>(&hb).is_err());
        bytes.push(1);
        assert!(strict::<Perception>(&bytes)
            .unwrap_err()
            .contains("trailing bytes"));
        // a Twist under the Clock type: 40 bytes too many
        let t = Twist {
            linear: Vector3 {
                x: 1.0,
                y: 0.0,
                z: 0.0,
            },
            ..Default::default()
        };
        assert!(cdr_encoding::from_bytes::<Clock, byteorder::LittleEndian>(&cdr(&t)).is_ok());
        assert!(strict::<Clock>(&cdr(&t)).is_err());
    }

    #[test]
    fn impossible_lengths_fail_without_allocating() {
        // tick 0, then a tuple count of 4e9 in a 20-byte sample
        let mut bytes = vec![0u8; 16];
        bytes.extend(4_000_000_000u32.to_le_bytes());
        assert!(strict::<Perception>(&bytes).is_err());
        // a short sample
        assert!(strict::<Perception>(&bytes[..10]).is_err());
        // a string of length 2^31
        let mut s = vec![0u8; 4];
        s.extend(0x8000_0000u32.to_le_bytes());
        assert!(strict::<Header>(&s).is_err());
    }
}
