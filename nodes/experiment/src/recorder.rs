//! The recording side of the main job (no DDS here): an MCAP file of every topic with
//! ROS 2 schemas, and the per-push bookkeeping shared with the in-process runner.

use eslas_msgs::RosMessage;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// Error writing the recording.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The MCAP writer.
    #[error("mcap {path}: {message}")]
    Mcap {
        /// File.
        path: String,
        /// What failed.
        message: String,
    },
    /// A message that does not encode as CDR.
    #[error("cdr encoding of {type_name}: {message}")]
    Cdr {
        /// ROS 2 type.
        type_name: String,
        /// What failed.
        message: String,
    },
}

/// CDR bytes of `msg` as they travel on the wire: the encapsulation header
/// `00 01 00 00` (CDR little endian) then the body.
pub fn cdr_bytes<T: Serialize + RosMessage>(msg: &T) -> Result<Vec<u8>, RecordError> {
    let body =
        cdr_encoding::to_vec::<T, byteorder::LittleEndian>(msg).map_err(|e| RecordError::Cdr {
            type_name: T::ros_type_name(),
            message: e.to_string(),
        })?;
    let mut out = Vec::with_capacity(body.len() + 4);
    out.extend_from_slice(&[0, 1, 0, 0]);
    out.extend_from_slice(&body);
    Ok(out)
}

/// An MCAP recording with ROS 2 (`ros2msg`) schemas and CDR messages, which Foxglove and
/// the `ros2 bag` MCAP plugin open.
pub struct McapRecorder {
    writer: mcap::Writer<BufWriter<File>>,
    channels: BTreeMap<String, u16>,
    sequence: u32,
    path: String,
}

impl McapRecorder {
    /// Creates `path`.
    pub fn create(path: &Path) -> Result<Self, RecordError> {
        let p = path.display().to_string();
        let file = File::create(path).map_err(|e| RecordError::Mcap {
            path: p.clone(),
            message: e.to_string(),
        })?;
        let writer = mcap::WriteOptions::new()
            .profile("ros2")
            .create(BufWriter::new(file))
            .map_err(|e| RecordError::Mcap {
                path: p.clone(),
                message: e.to_string(),
            })?;
        Ok(Self {
            writer,
            channels: BTreeMap::new(),
            sequence: 0,
            path: p,
        })
    }

    fn err(&self, e: impl std::fmt::Display) -> RecordError {
        RecordError::Mcap {
            path: self.path.clone(),
            message: e.to_string(),
        }
    }

    /// The channel of `topic`, created on first use with the schema of `type_name`.
    fn channel(
        &mut self,
        topic: &str,
        type_name: &str,
        schema_text: &str,
    ) -> Result<u16, RecordError> {
        if let Some(&id) = self.channels.get(topic) {
            return Ok(id);
        }
        let schema = self
            .writer
            .add_schema(
                type_name,
                eslas_msgs::schema::SCHEMA_ENCODING,
                schema_text.as_bytes(),
            )
            .map_err(|e| self.err(e))?;
        let id = self
            .writer
            .add_channel(
                schema,
                topic,
                eslas_msgs::schema::MESSAGE_ENCODING,
                &BTreeMap::new(),
            )
            .map_err(|e| self.err(e))?;
        self.channels.insert(topic.to_string(), id);
        Ok(id)
    }

    /// Records CDR bytes `data` (with encapsulation header) of ROS 2 type `type_name`
    /// (`pkg/msg/Name`, schema text `schema_text`) on `topic` at `log_time_ns`.
    pub fn write_raw(
        &mut self,
        topic: &str,
        type_name: &str,
        schema_text: &str,
        log_time_ns: u64,
        data: &[u8],
    ) -> Result<(), RecordError> {
        let channel_id = self.channel(topic, type_name, schema_text)?;
        self.sequence = self.sequence.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(|e| self.err(e))
    }

    /// Records `msg` on `topic` at `log_time_ns` (sim time in nanoseconds).
    pub fn write<T: Serialize + RosMessage>(
        &mut self,
        topic: &str,
        log_time_ns: u64,
        msg: &T,
    ) -> Result<(), RecordError> {
        let schema = T::ros2msg_schema().map_err(|e| self.err(e))?;
        let data = cdr_bytes(msg)?;
        self.write_raw(topic, &T::ros_type_name(), &schema, log_time_ns, &data)
    }

    /// Writes the summary section and closes the file.
    pub fn finish(mut self) -> Result<(), RecordError> {
        self.writer.finish().map(|_| ()).map_err(|e| self.err(e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use eslas_msgs::{Perception, PerceptionTuple};

    #[test]
    fn recording_reads_back_with_schemas() {
        let dir = std::env::temp_dir().join(format!("eslas_mcap_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.mcap");
        let mut rec = McapRecorder::create(&path).unwrap();
        let p = Perception {
            tick: 3,
            tuples: vec![PerceptionTuple::new("puck0", "angle", 0.5)],
            ..Default::default()
        };
        rec.write("/perception", 5, &p).unwrap();
        rec.write("/perception", 6, &p).unwrap();
        rec.finish().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let msgs: Vec<_> = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| m.unwrap())
            .collect();
        assert_eq!(msgs.len(), 2);
        let ch = &msgs[0].channel;
        assert_eq!(ch.topic, "/perception");
        assert_eq!(ch.message_encoding, "cdr");
        let schema = ch.schema.as_ref().unwrap();
        assert_eq!(schema.name, "eslas_msgs/msg/Perception");
        assert_eq!(schema.encoding, "ros2msg");
        assert!(String::from_utf8_lossy(&schema.data).contains("MSG: eslas_msgs/PerceptionTuple"));
        assert_eq!(&msgs[0].data[..4], &[0, 1, 0, 0]);
        let (back, _) =
            cdr_encoding::from_bytes::<Perception, byteorder::LittleEndian>(&msgs[0].data[4..])
                .unwrap();
        assert_eq!(back, p);
        std::fs::remove_dir_all(&dir).ok();
    }
}
