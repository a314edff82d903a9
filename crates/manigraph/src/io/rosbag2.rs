//! ROS 2 bags (rosbag2): a bag folder, its `metadata.yaml` naming its files, in sqlite3
//! (`.db3`, read with SQLite itself through `rusqlite`) or MCAP storage, each uncompressed or
//! zstd-compressed by file or by message as `ros2 bag record --compression-mode` writes
//! them. The messages of [`super::mcap`]'s table, CDR-serialised, one stream per topic as
//! from an MCAP file, each message at the time the [`TopicChoice`]'s stamps give (its
//! header's, or an unset one's log time); other topics are skipped, and a bag
//! with none of these is an error. The message definitions a bag holds (MCAP schemas; the
//! `message_definitions` table of sqlite3 storage since ROS 2 Iron) read the topics a
//! [`TopicChoice`] names, of any type ([`super::rosmsg`]), and are checked where a type's
//! layout has variants ([`super::biotac_hand::check_definition`]).
//!
//! Also read: one file of a bag alone (stored and compressed as the `metadata.yaml` beside
//! it says, where it lists the file; else a `.db3` or `.mcap` by its extension,
//! uncompressed), and a folder of `.db3` files without its `metadata.yaml`, as a recording
//! stopped before it was written leaves them (read in the order of their names,
//! uncompressed).
//!
//! A bag split into several files is one recording: a topic is one stream across the files,
//! its streams in the order the topics first appear. Its `/tf` and `/tf_static` give the
//! pose streams of the frames a [`TfChoice`] names ([`read_with`]).

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rusqlite::{Connection, OpenFlags};
use yaml_rust2::{Yaml, YamlLoader};

use super::ReadError;
use super::mcap::{self, RosStreams};
use super::rosmsg::TopicChoice;
use super::rosmsg::Wire;
use super::tf::TfChoice;
use crate::signals::Recording;

/// A bag's metadata file, in its folder.
pub const METADATA: &str = "metadata.yaml";

/// The storage a bag's files are in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Storage {
    /// SQLite databases (`.db3`).
    Sqlite3,
    /// MCAP files.
    Mcap,
}

/// How a bag is compressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compression {
    /// Not at all.
    None,
    /// Each file as a whole, with zstd (`NAME.db3.zstd`, `NAME.mcap.zstd`).
    File,
    /// Each message's bytes, with zstd.
    Message,
}

/// What a bag's `metadata.yaml` tells the reader.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BagInfo {
    /// The storage of its files.
    pub storage: Storage,
    /// Their compression.
    pub compression: Compression,
    /// The files, relative to the bag's folder, in the order they were recorded.
    pub files: Vec<PathBuf>,
}

/// Whether `dir` is a bag folder: it has a `metadata.yaml` of a bag (one that names
/// `rosbag2_bagfile_information`), or `.db3` files directly in it.
pub fn is_bag(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join(METADATA))
        .is_ok_and(|text| text.contains("rosbag2_bagfile_information"))
        || db3_files(dir).is_ok_and(|f| !f.is_empty())
}

fn db3_files(dir: &Path) -> Result<Vec<PathBuf>, ReadError> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| ReadError::new(dir, format!("cannot list: {e}")))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e.eq_ignore_ascii_case("db3")))
        .collect();
    files.sort();
    Ok(files)
}

/// The line of `key` (the first of that name) in `text`, for errors about its value.
fn line_of(text: &str, key: &str) -> Option<usize> {
    let prefix = format!("{key}:");
    text.lines()
        .position(|l| l.trim_start().starts_with(&prefix))
        .map(|i| i + 1)
}

/// Reads the `metadata.yaml` of the bag folder `dir`.
pub fn read_metadata(dir: &Path) -> Result<BagInfo, ReadError> {
    let path = dir.join(METADATA);
    let text = super::read_text(&path)?;
    let docs = YamlLoader::load_from_str(&text).map_err(|e| {
        ReadError::new(&path, format!("not YAML: {}", e.info())).at_line(e.marker().line())
    })?;
    let info = &docs.first().unwrap_or(&Yaml::BadValue)["rosbag2_bagfile_information"];
    if info.as_hash().is_none() {
        return Err(ReadError::new(
            &path,
            "not a rosbag2 metadata file: no rosbag2_bagfile_information mapping",
        ));
    }
    let field_error = |key: &str, message: String| {
        let e = ReadError::new(
            &path,
            format!("rosbag2_bagfile_information.{key}: {message}"),
        );
        match line_of(&text, key) {
            Some(line) => e.at_line(line),
            None => e,
        }
    };
    // An absent or empty string, as rosbag2 writes "no compression".
    let text_field = |key: &str| -> Result<String, ReadError> {
        match &info[key] {
            Yaml::String(s) => Ok(s.clone()),
            Yaml::Null | Yaml::BadValue => Ok(String::new()),
            other => Err(field_error(key, format!("{other:?} is not a string"))),
        }
    };
    let storage = match text_field("storage_identifier")?.as_str() {
        "sqlite3" => Storage::Sqlite3,
        "mcap" => Storage::Mcap,
        "" => return Err(field_error("storage_identifier", "missing".into())),
        other => {
            return Err(field_error(
                "storage_identifier",
                format!("{other:?} is not a storage this reader knows (sqlite3, mcap)"),
            ));
        }
    };
    let compression = match text_field("compression_mode")?
        .to_ascii_lowercase()
        .as_str()
    {
        "" | "none" => Compression::None,
        "file" => Compression::File,
        "message" => Compression::Message,
        other => {
            return Err(field_error(
                "compression_mode",
                format!("{other:?} is not FILE, MESSAGE or empty"),
            ));
        }
    };
    if compression != Compression::None {
        let format = text_field("compression_format")?;
        if !format.eq_ignore_ascii_case("zstd") {
            return Err(field_error(
                "compression_format",
                format!("{format:?} is not a compression this reader knows (zstd)"),
            ));
        }
    }
    let Some(listed) = info["relative_file_paths"].as_vec() else {
        return Err(field_error(
            "relative_file_paths",
            "missing, or not a list".into(),
        ));
    };
    let mut files = Vec::with_capacity(listed.len());
    for (i, f) in listed.iter().enumerate() {
        let Some(name) = f.as_str() else {
            return Err(field_error(
                "relative_file_paths",
                format!("entry {} is not a file name", i + 1),
            ));
        };
        // rosbag2 before Humble wrote the paths with the bag's folder in front.
        let in_dir = dir.join(name);
        let relative = if in_dir.is_file() {
            PathBuf::from(name)
        } else {
            match Path::new(name).file_name() {
                Some(base) if dir.join(base).is_file() => PathBuf::from(base),
                _ => {
                    return Err(field_error(
                        "relative_file_paths",
                        format!("{name} is not a file in {}", dir.display()),
                    ));
                }
            }
        };
        files.push(relative);
    }
    if files.is_empty() {
        return Err(field_error("relative_file_paths", "no files".into()));
    }
    Ok(BagInfo {
        storage,
        compression,
        files,
    })
}

/// The streams of the messages in a bag read so far, and the key of each topic.
struct Topics {
    streams: RosStreams,
    keys: BTreeMap<String, u32>,
}

/// The key of `topic` in `keys`, a new one for a topic not seen before: a topic keeps one
/// across the files of a bag.
fn topic_key(keys: &mut BTreeMap<String, u32>, topic: &str) -> u32 {
    if let Some(&key) = keys.get(topic) {
        return key;
    }
    let key = keys.len() as u32;
    keys.insert(topic.to_owned(), key);
    key
}

/// Reads the bag at `path`: a bag folder, or one `.db3` file of one.
///
/// ```
/// use manigraph::io::rosbag2;
/// use manigraph::signals::StreamKind;
/// use std::path::Path;
/// // The HIRO trial S-02 as a ROS 2 bag, its database zstd-compressed (the repository's
/// // fixtures, written by the `rosbags` library).
/// let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
/// let bag = fixtures.join("rosbag2/sqlite3_file_zstd");
/// let recording = rosbag2::read(&bag)?;
/// let wrench = recording.stream(StreamKind::Wrench).expect("the /wrench topic");
/// assert_eq!((wrench.name.as_str(), wrench.times.len()), ("wrench", 6659));
/// # Ok::<(), manigraph::io::ReadError>(())
/// ```
pub fn read(path: &Path) -> Result<Recording, ReadError> {
    read_with(path, &TfChoice::default())
}

/// Reads the bag at `path`, and the pose streams of the `/tf` frames `tf` names.
pub fn read_with(path: &Path, tf: &TfChoice) -> Result<Recording, ReadError> {
    read_streams(path, &TopicChoice::default())?.finish_with(path, tf)
}

/// The messages of `path`, before the streams are put together ([`RosStreams`]), the
/// topics `chosen` names read by their definitions.
pub(crate) fn read_streams(path: &Path, chosen: &TopicChoice) -> Result<RosStreams, ReadError> {
    let mut topics = Topics {
        streams: RosStreams::new(chosen),
        keys: BTreeMap::new(),
    };
    if path.is_file() {
        // One file of a bag: stored and compressed as the metadata beside it says where it
        // lists the file; else told by its extension, uncompressed.
        let listed = match path.parent() {
            Some(dir) if dir.join(METADATA).is_file() => {
                let info = read_metadata(dir)?;
                let name = path.file_name();
                info.files
                    .iter()
                    .any(|f| Some(f.as_os_str()) == name)
                    .then_some((info.storage, info.compression))
            }
            _ => None,
        };
        let is_mcap = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("mcap"));
        let (storage, compression) = listed.unwrap_or(if is_mcap {
            (Storage::Mcap, Compression::None)
        } else {
            (Storage::Sqlite3, Compression::None)
        });
        read_storage_file(path, storage, compression, &mut topics)?;
        return Ok(topics.streams);
    }
    if !path.join(METADATA).is_file() {
        let files = db3_files(path)?;
        if files.is_empty() {
            return Err(ReadError::new(
                path,
                format!("not a ROS 2 bag: no {METADATA} and no .db3 files"),
            ));
        }
        for file in files {
            read_storage_file(&file, Storage::Sqlite3, Compression::None, &mut topics)?;
        }
        return Ok(topics.streams);
    }
    let info = read_metadata(path)?;
    if info.storage == Storage::Mcap && info.compression == Compression::Message {
        return Err(ReadError::new(
            &path.join(METADATA),
            "rosbag2_bagfile_information.compression_mode: MESSAGE compression of MCAP storage is not read (MCAP compresses its own chunks; record with --compression-mode file, or none)",
        ));
    }
    for file in &info.files {
        read_storage_file(
            &path.join(file),
            info.storage,
            info.compression,
            &mut topics,
        )?;
    }
    Ok(topics.streams)
}

/// Adds the messages of one storage file of a bag to `topics`.
fn read_storage_file(
    file: &Path,
    storage: Storage,
    compression: Compression,
    topics: &mut Topics,
) -> Result<(), ReadError> {
    match storage {
        Storage::Sqlite3 => read_sqlite_file(file, compression, topics),
        Storage::Mcap => {
            let bytes = match compression {
                Compression::File => decompress_file(file)?,
                _ => std::fs::read(file)
                    .map_err(|e| ReadError::new(file, format!("cannot read: {e}")))?,
            };
            let keys = &mut topics.keys;
            mcap::add_messages(file, &bytes, &mut topics.streams, |_, topic| {
                topic_key(keys, topic)
            })
        }
    }
}

fn decompress_file(path: &Path) -> Result<Vec<u8>, ReadError> {
    let file =
        std::fs::File::open(path).map_err(|e| ReadError::new(path, format!("cannot read: {e}")))?;
    zstd::stream::decode_all(file)
        .map_err(|e| ReadError::new(path, format!("not a zstd-compressed file: {e}")))
}

/// Opens one sqlite3 storage file, decompressed in memory if it is compressed as a whole.
fn open_sqlite(path: &Path, compression: Compression) -> Result<Connection, ReadError> {
    let sql = |e: rusqlite::Error| ReadError::new(path, format!("SQLite: {e}"));
    if compression == Compression::File {
        let bytes = decompress_file(path)?;
        let mut connection = Connection::open_in_memory().map_err(sql)?;
        connection
            .deserialize_read_exact(rusqlite::MAIN_DB, &bytes[..], bytes.len(), true)
            .map_err(sql)?;
        return Ok(connection);
    }
    if !path.is_file() {
        return Err(ReadError::new(path, "no such file"));
    }
    Connection::open_with_flags(
        path,
        OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX,
    )
    .map_err(sql)
}

/// A topic of a sqlite3 storage file.
struct Topic {
    name: String,
    message_type: String,
    /// `None` for a serialisation other than CDR: skipped.
    encoding: Option<Wire>,
    /// Its key among the bag's topics ([`topic_key`]).
    key: u32,
}

fn read_sqlite_file(
    path: &Path,
    compression: Compression,
    topics: &mut Topics,
) -> Result<(), ReadError> {
    let connection = open_sqlite(path, compression)?;
    let sql = |what: &str, e: rusqlite::Error| {
        ReadError::new(path, format!("not a rosbag2 sqlite3 file ({what}): {e}"))
    };
    let mut by_id: BTreeMap<i64, Topic> = BTreeMap::new();
    {
        let mut statement = connection
            .prepare("SELECT id, name, type, serialization_format FROM topics ORDER BY id")
            .map_err(|e| sql("its topics table", e))?;
        let mut rows = statement.query([]).map_err(|e| sql("its topics", e))?;
        while let Some(row) = rows.next().map_err(|e| sql("its topics", e))? {
            let read = |i| row.get::<_, String>(i).map_err(|e| sql("a topic", e));
            let id: i64 = row.get(0).map_err(|e| sql("a topic id", e))?;
            let name = read(1)?;
            let encoding = (read(3)? == "cdr").then_some(Wire::Cdr);
            let key = topic_key(&mut topics.keys, name.trim_start_matches('/'));
            by_id.insert(
                id,
                Topic {
                    name,
                    message_type: read(2)?,
                    encoding,
                    key,
                },
            );
        }
    }
    // Bags of ROS 2 Iron and later hold their topics' message definitions.
    let has_definitions = connection
        .query_row(
            "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' \
             AND name = 'message_definitions'",
            [],
            |row| row.get::<_, i64>(0),
        )
        .map_err(|e| sql("its tables", e))?
        > 0;
    let mut definitions: BTreeMap<String, String> = BTreeMap::new();
    if has_definitions {
        let mut statement = connection
            .prepare(
                "SELECT topic_type, encoded_message_definition FROM message_definitions \
                 WHERE encoding = 'ros2msg'",
            )
            .map_err(|e| sql("its message_definitions table", e))?;
        let rows = statement
            .query_map([], |row| Ok((row.get(0)?, row.get(1)?)))
            .map_err(|e| sql("its message definitions", e))?;
        for row in rows {
            let (topic_type, definition) = row.map_err(|e| sql("a message definition", e))?;
            definitions.insert(topic_type, definition);
        }
    }
    for topic in by_id.values() {
        let name = topic.name.trim_start_matches('/');
        let definition = definitions.get(&topic.message_type).map(String::as_bytes);
        topics
            .streams
            .register(topic.key, name, &topic.message_type, definition)
            .map_err(|e| ReadError::new(path, format!("topic {}: {e}", topic.name)))?;
    }
    let mut statement = connection
        .prepare("SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id")
        .map_err(|e| sql("its messages table", e))?;
    let mut rows = statement.query([]).map_err(|e| sql("its messages", e))?;
    let mut index = 0usize;
    while let Some(row) = rows.next().map_err(|e| sql("its messages", e))? {
        let n = index;
        index += 1;
        let at = |message: String| ReadError::new(path, format!("message {n}: {message}"));
        let topic_id: i64 = row.get(0).map_err(|e| at(format!("topic id: {e}")))?;
        let Some(topic) = by_id.get(&topic_id) else {
            return Err(at(format!(
                "topic id {topic_id} is not in the topics table"
            )));
        };
        let Some(encoding) = topic.encoding else {
            let name = topic.name.trim_start_matches('/');
            topics
                .streams
                .skip(name, &topic.message_type)
                .map_err(|e| at(format!("topic {}: {e}", topic.name)))?;
            continue;
        };
        let ns: i64 = row.get(1).map_err(|e| at(format!("timestamp: {e}")))?;
        let log_time = ns as f64 * 1e-9;
        let blob = row
            .get_ref(2)
            .and_then(|v| v.as_blob().map_err(Into::into))
            .map_err(|e| at(format!("data is not bytes: {e}")))?;
        let data: Cow<[u8]> = match compression {
            Compression::Message => Cow::Owned(zstd::stream::decode_all(blob).map_err(|e| {
                at(format!(
                    "not zstd-compressed, as the bag's compression mode MESSAGE says: {e}"
                ))
            })?),
            _ => Cow::Borrowed(blob),
        };
        let name = topic.name.trim_start_matches('/');
        topics
            .streams
            .add(
                topic.key,
                name,
                &topic.message_type,
                encoding,
                None,
                &data,
                log_time,
            )
            .map_err(|e| at(format!("topic {}: {e}", topic.name)))?;
    }
    Ok(())
}
