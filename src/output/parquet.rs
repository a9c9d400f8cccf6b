//! A Parquet table writer for typed columns (telemetry and sweep tables), on the
//! `parquet` crate's column writers without its arrow layer.
//!
//! The files are the files arrow-rs's `ArrowWriter` writes for the same columns, byte
//! for byte: the same Parquet schema (root `arrow_schema`, unsigned integers as
//! `INT32`/`INT64` with an unsigned integer annotation, strings as `BYTE_ARRAY` with the
//! string annotation), the Arrow schema in the `ARROW:schema` key (so that pandas,
//! polars and pyarrow restore the Arrow types), each row group's column chunks encoded
//! in memory and spliced into the file in column order, and the same write calls per
//! batch (the column writer's mini-batches and page boundaries follow from them).
//! Leaving out arrow cut the release build from 347 s to 235 s from a fresh clone.
//!
//! One difference is out of reach of every file written today: for a dictionary-encoded
//! string column arrow-rs estimates a data page's size one byte larger than the column
//! writer does, which could move a page break that falls at the page *size* limit. The
//! pages here end at the row-count limit long before (telemetry's `mode` column: about
//! 80 KB a page against 1 MiB), and `runs.parquet` has no dictionaries.

use std::io::Write;
use std::sync::{Arc, Mutex};

use bytes::Bytes;
use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::column::page::{CompressedPage, PageWriteSpec, PageWriter};
use parquet::column::writer::{get_column_writer, ColumnWriter};
use parquet::data_type::ByteArray;
use parquet::errors::ParquetError;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{WriterProperties, WriterPropertiesBuilder};
use parquet::file::writer::{SerializedFileWriter, SerializedPageWriter, TrackedWrite};
use parquet::schema::types::{ColumnDescPtr, SchemaDescriptor, Type};

/// The type of a column's values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    F64,
    I64,
    U64,
    U32,
    U8,
    Bool,
    Utf8,
}

/// One column of a table: its name, value type and whether it may hold nulls.
#[derive(Clone, Debug)]
pub(crate) struct Column {
    pub name: String,
    pub kind: Kind,
    pub nullable: bool,
}

impl Column {
    pub fn new(name: &str, kind: Kind, nullable: bool) -> Column {
        Column {
            name: name.to_string(),
            kind,
            nullable,
        }
    }
}

/// One column's values for a batch of rows. A column declared nullable takes the
/// `Option` form, one declared non-null the plain form.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Values<'a> {
    F64(&'a [f64]),
    F64Opt(&'a [Option<f64>]),
    I64(&'a [i64]),
    U64(&'a [u64]),
    U64Opt(&'a [Option<u64>]),
    U32(&'a [u32]),
    U8(&'a [u8]),
    Bool(&'a [bool]),
    BoolOpt(&'a [Option<bool>]),
    Utf8(&'a [ByteArray]),
    Utf8Opt(&'a [Option<ByteArray>]),
}

impl Values<'_> {
    fn len(&self) -> usize {
        match self {
            Values::F64(v) => v.len(),
            Values::F64Opt(v) => v.len(),
            Values::I64(v) => v.len(),
            Values::U64(v) => v.len(),
            Values::U64Opt(v) => v.len(),
            Values::U32(v) => v.len(),
            Values::U8(v) => v.len(),
            Values::Bool(v) => v.len(),
            Values::BoolOpt(v) => v.len(),
            Values::Utf8(v) => v.len(),
            Values::Utf8Opt(v) => v.len(),
        }
    }

    /// The kind and nullability these values are for.
    fn shape(&self) -> (Kind, bool) {
        match self {
            Values::F64(_) => (Kind::F64, false),
            Values::F64Opt(_) => (Kind::F64, true),
            Values::I64(_) => (Kind::I64, false),
            Values::U64(_) => (Kind::U64, false),
            Values::U64Opt(_) => (Kind::U64, true),
            Values::U32(_) => (Kind::U32, false),
            Values::U8(_) => (Kind::U8, false),
            Values::Bool(_) => (Kind::Bool, false),
            Values::BoolOpt(_) => (Kind::Bool, true),
            Values::Utf8(_) => (Kind::Utf8, false),
            Values::Utf8Opt(_) => (Kind::Utf8, true),
        }
    }

    fn slice(&self, from: usize, to: usize) -> Self {
        match *self {
            Values::F64(v) => Values::F64(&v[from..to]),
            Values::F64Opt(v) => Values::F64Opt(&v[from..to]),
            Values::I64(v) => Values::I64(&v[from..to]),
            Values::U64(v) => Values::U64(&v[from..to]),
            Values::U64Opt(v) => Values::U64Opt(&v[from..to]),
            Values::U32(v) => Values::U32(&v[from..to]),
            Values::U8(v) => Values::U8(&v[from..to]),
            Values::Bool(v) => Values::Bool(&v[from..to]),
            Values::BoolOpt(v) => Values::BoolOpt(&v[from..to]),
            Values::Utf8(v) => Values::Utf8(&v[from..to]),
            Values::Utf8Opt(v) => Values::Utf8Opt(&v[from..to]),
        }
    }
}

/// Writes a table of typed columns as Parquet, row group by row group.
pub(crate) struct Table<W: Write + Send> {
    file: SerializedFileWriter<W>,
    columns: Vec<Column>,
    descr: Vec<ColumnDescPtr>,
    props: Arc<WriterProperties>,
    max_rows: usize,
    group: Option<Group>,
}

/// The row group being encoded: one column writer per column, each into its own
/// in-memory chunk.
struct Group {
    writers: Vec<(ColumnWriter<'static>, Chunk)>,
    rows: usize,
}

impl Group {
    fn new(descr: &[ColumnDescPtr], props: &Arc<WriterProperties>) -> Group {
        let writers = descr
            .iter()
            .map(|d| {
                let chunk: Chunk = Arc::new(Mutex::new(TrackedWrite::new(Vec::new())));
                let pages = Box::new(MemoryPages(chunk.clone()));
                (get_column_writer(d.clone(), props.clone(), pages), chunk)
            })
            .collect();
        Group { writers, rows: 0 }
    }
}

type Chunk = Arc<Mutex<TrackedWrite<Vec<u8>>>>;

/// A page writer that keeps a column chunk's pages in memory.
struct MemoryPages(Chunk);

impl PageWriter for MemoryPages {
    fn write_page(&mut self, page: CompressedPage) -> parquet::errors::Result<PageWriteSpec> {
        let mut sink = self.0.lock().map_err(|_| poisoned())?;
        SerializedPageWriter::new(&mut sink).write_page(page)
    }

    fn close(&mut self) -> parquet::errors::Result<()> {
        Ok(())
    }
}

/// A failed write of the Parquet file at `path`, as the commands report it.
pub(crate) fn write_error(path: &std::path::Path, e: ParquetError) -> crate::error::Error {
    crate::error::Error::Runtime(format!("cannot write '{}': {e}", path.display()))
}

fn poisoned() -> ParquetError {
    ParquetError::General("a column chunk's lock was poisoned".into())
}

impl<W: Write + Send> Table<W> {
    /// A table with these columns; `props` sets compression, statistics, dictionaries
    /// and the row group size (the Arrow schema key is added here).
    pub fn new(
        sink: W,
        columns: Vec<Column>,
        props: WriterPropertiesBuilder,
    ) -> parquet::errors::Result<Table<W>> {
        let mut fields = Vec::with_capacity(columns.len());
        for c in &columns {
            fields.push(Arc::new(parquet_type(c)?));
        }
        let root = Type::group_type_builder("arrow_schema")
            .with_fields(fields)
            .build()?;
        let schema = SchemaDescriptor::new(Arc::new(root));
        let props = props
            .set_key_value_metadata(Some(vec![KeyValue::new(
                "ARROW:schema".to_string(),
                arrow_schema_value(&columns),
            )]))
            .build();
        let props = Arc::new(props);
        let file = SerializedFileWriter::new(sink, schema.root_schema_ptr(), props.clone())?;
        Ok(Table {
            file,
            descr: schema.columns().to_vec(),
            max_rows: props.max_row_group_size(),
            columns,
            props,
            group: None,
        })
    }

    /// Writes a batch of rows: one `Values` per column, in column order, all of one
    /// length. A batch that would overfill the row group is split at its end.
    pub fn write(&mut self, batch: &[Values<'_>]) -> parquet::errors::Result<()> {
        if batch.len() != self.columns.len() {
            return Err(ParquetError::General(format!(
                "a batch of {} columns for a table of {}",
                batch.len(),
                self.columns.len()
            )));
        }
        let rows = batch.first().map_or(0, Values::len);
        for (c, v) in self.columns.iter().zip(batch) {
            if v.shape() != (c.kind, c.nullable) || v.len() != rows {
                return Err(ParquetError::General(format!(
                    "column '{}' ({:?}, nullable {}) given {} values as {:?}",
                    c.name,
                    c.kind,
                    c.nullable,
                    v.len(),
                    v.shape()
                )));
            }
        }
        if rows == 0 {
            return Ok(());
        }
        let buffered = self.group.as_ref().map_or(0, |g| g.rows);
        if buffered + rows > self.max_rows {
            let fits = self.max_rows - buffered;
            let head: Vec<Values<'_>> = batch.iter().map(|v| v.slice(0, fits)).collect();
            let tail: Vec<Values<'_>> = batch.iter().map(|v| v.slice(fits, rows)).collect();
            self.write(&head)?;
            return self.write(&tail);
        }
        let (descr, props) = (&self.descr, &self.props);
        let group = self.group.get_or_insert_with(|| Group::new(descr, props));
        for ((writer, _), values) in group.writers.iter_mut().zip(batch) {
            write_column(writer, values)?;
        }
        group.rows += rows;
        if group.rows >= self.max_rows {
            self.flush()?;
        }
        Ok(())
    }

    /// Closes the row group being encoded and splices its column chunks into the file.
    fn flush(&mut self) -> parquet::errors::Result<()> {
        let Some(group) = self.group.take() else {
            return Ok(());
        };
        let mut row_group = self.file.next_row_group()?;
        for (writer, chunk) in group.writers {
            let close = writer.close()?;
            let data = {
                let mut sink = chunk.lock().map_err(|_| poisoned())?;
                std::mem::replace(&mut *sink, TrackedWrite::new(Vec::new())).into_inner()?
            };
            row_group.append_column(&Bytes::from(data), close)?;
        }
        row_group.close()?;
        Ok(())
    }

    /// Writes the last row group and the footer.
    pub fn close(mut self) -> parquet::errors::Result<()> {
        self.flush()?;
        self.file.close()?;
        Ok(())
    }
}

/// Definition levels for a nullable column (1 present, 0 null) and its present values.
fn present<T: Clone>(values: &[Option<T>]) -> (Vec<T>, Vec<i16>) {
    let mut out = Vec::with_capacity(values.len());
    let levels = values
        .iter()
        .map(|v| match v {
            Some(x) => {
                out.push(x.clone());
                1
            }
            None => 0,
        })
        .collect();
    (out, levels)
}

fn write_column(writer: &mut ColumnWriter<'_>, values: &Values<'_>) -> parquet::errors::Result<()> {
    let wrong = || ParquetError::General("a column writer of another physical type".into());
    match (writer, *values) {
        (ColumnWriter::DoubleColumnWriter(w), Values::F64(v)) => {
            w.write_batch(v, None, None)?;
        }
        (ColumnWriter::DoubleColumnWriter(w), Values::F64Opt(v)) => {
            let (v, def) = present(v);
            w.write_batch(&v, Some(&def), None)?;
        }
        (ColumnWriter::Int64ColumnWriter(w), Values::I64(v)) => {
            w.write_batch(v, None, None)?;
        }
        // Unsigned values are stored as their two's-complement bits (as arrow-rs and
        // the C++ writer do); the column's unsigned annotation restores them.
        (ColumnWriter::Int64ColumnWriter(w), Values::U64(v)) => {
            let v: Vec<i64> = v.iter().map(|&x| x as i64).collect();
            w.write_batch(&v, None, None)?;
        }
        (ColumnWriter::Int64ColumnWriter(w), Values::U64Opt(v)) => {
            let (v, def) = present(v);
            let v: Vec<i64> = v.iter().map(|&x| x as i64).collect();
            w.write_batch(&v, Some(&def), None)?;
        }
        (ColumnWriter::Int32ColumnWriter(w), Values::U32(v)) => {
            let v: Vec<i32> = v.iter().map(|&x| x as i32).collect();
            w.write_batch(&v, None, None)?;
        }
        (ColumnWriter::Int32ColumnWriter(w), Values::U8(v)) => {
            let v: Vec<i32> = v.iter().map(|&x| i32::from(x)).collect();
            w.write_batch(&v, None, None)?;
        }
        (ColumnWriter::BoolColumnWriter(w), Values::Bool(v)) => {
            w.write_batch(v, None, None)?;
        }
        (ColumnWriter::BoolColumnWriter(w), Values::BoolOpt(v)) => {
            let (v, def) = present(v);
            w.write_batch(&v, Some(&def), None)?;
        }
        (ColumnWriter::ByteArrayColumnWriter(w), Values::Utf8(v)) => {
            w.write_batch(v, None, None)?;
        }
        (ColumnWriter::ByteArrayColumnWriter(w), Values::Utf8Opt(v)) => {
            let (v, def) = present(v);
            w.write_batch(&v, Some(&def), None)?;
        }
        _ => return Err(wrong()),
    }
    Ok(())
}

/// The Parquet type arrow-rs gives an Arrow field of this kind.
fn parquet_type(c: &Column) -> parquet::errors::Result<Type> {
    let unsigned = |bits| {
        Some(LogicalType::Integer {
            bit_width: bits,
            is_signed: false,
        })
    };
    let (physical, logical) = match c.kind {
        Kind::F64 => (Physical::DOUBLE, None),
        Kind::I64 => (Physical::INT64, None),
        Kind::U64 => (Physical::INT64, unsigned(64)),
        Kind::U32 => (Physical::INT32, unsigned(32)),
        Kind::U8 => (Physical::INT32, unsigned(8)),
        Kind::Bool => (Physical::BOOLEAN, None),
        Kind::Utf8 => (Physical::BYTE_ARRAY, Some(LogicalType::String)),
    };
    let repetition = if c.nullable {
        Repetition::OPTIONAL
    } else {
        Repetition::REQUIRED
    };
    Type::primitive_type_builder(&c.name, physical)
        .with_logical_type(logical)
        .with_repetition(repetition)
        .build()
}

/// The `ARROW:schema` value: the Arrow IPC schema message of these columns (a
/// FlatBuffer, built in the order arrow-rs builds it), after the legacy IPC prefix
/// (0xFFFFFFFF and the message length), in standard base64.
fn arrow_schema_value(columns: &[Column]) -> String {
    let message = arrow_schema_message(columns);
    let mut bytes = Vec::with_capacity(message.len() + 8);
    bytes.extend_from_slice(&[0xff; 4]);
    bytes.extend_from_slice(&(message.len() as u32).to_le_bytes());
    bytes.extend_from_slice(&message);
    base64(&bytes)
}

/// Table slots and enum values of the Arrow IPC format (`Schema.fbs`, `Message.fbs`).
mod fb {
    pub const FIELD_NAME: u16 = 4;
    pub const FIELD_NULLABLE: u16 = 6;
    pub const FIELD_TYPE_TYPE: u16 = 8;
    pub const FIELD_TYPE: u16 = 10;
    pub const FIELD_CHILDREN: u16 = 14;
    pub const SCHEMA_FIELDS: u16 = 6;
    pub const INT_BIT_WIDTH: u16 = 4;
    pub const INT_IS_SIGNED: u16 = 6;
    pub const FLOAT_PRECISION: u16 = 4;
    pub const MESSAGE_VERSION: u16 = 4;
    pub const MESSAGE_HEADER_TYPE: u16 = 6;
    pub const MESSAGE_HEADER: u16 = 8;
    pub const MESSAGE_BODY_LENGTH: u16 = 10;
    /// `Type` union tags.
    pub const TYPE_INT: u8 = 2;
    pub const TYPE_FLOATING_POINT: u8 = 3;
    pub const TYPE_UTF8: u8 = 5;
    pub const TYPE_BOOL: u8 = 6;
    pub const PRECISION_HALF: i16 = 0;
    pub const PRECISION_DOUBLE: i16 = 2;
    /// `MetadataVersion::V1` (the default) and `V5` (what arrow-rs writes).
    pub const VERSION_V1: i16 = 0;
    pub const VERSION_V5: i16 = 4;
    /// `MessageHeader::Schema`.
    pub const HEADER_SCHEMA: u8 = 1;
}

fn arrow_schema_message(columns: &[Column]) -> Vec<u8> {
    use flatbuffers::{FlatBufferBuilder, UnionWIPOffset, WIPOffset};
    let mut fbb = FlatBufferBuilder::new();
    let mut fields = Vec::with_capacity(columns.len());
    for c in columns {
        let name = fbb.create_string(&c.name);
        let no_children: [WIPOffset<UnionWIPOffset>; 0] = [];
        // arrow-rs builds a primitive type's empty child list before its type table,
        // and Bool's and Utf8's after.
        let (tag, ty, children) = match c.kind {
            Kind::Bool | Kind::Utf8 => {
                let start = fbb.start_table();
                let ty = fbb.end_table(start).as_union_value();
                let children = fbb.create_vector(&no_children);
                let tag = if c.kind == Kind::Bool {
                    fb::TYPE_BOOL
                } else {
                    fb::TYPE_UTF8
                };
                (tag, ty, children)
            }
            Kind::F64 => {
                let children = fbb.create_vector(&no_children);
                let start = fbb.start_table();
                fbb.push_slot::<i16>(
                    fb::FLOAT_PRECISION,
                    fb::PRECISION_DOUBLE,
                    fb::PRECISION_HALF,
                );
                let ty = fbb.end_table(start).as_union_value();
                (fb::TYPE_FLOATING_POINT, ty, children)
            }
            Kind::I64 | Kind::U64 | Kind::U32 | Kind::U8 => {
                let (bits, signed) = match c.kind {
                    Kind::I64 => (64, true),
                    Kind::U64 => (64, false),
                    Kind::U32 => (32, false),
                    _ => (8, false),
                };
                let children = fbb.create_vector(&no_children);
                let start = fbb.start_table();
                fbb.push_slot::<bool>(fb::INT_IS_SIGNED, signed, false);
                fbb.push_slot::<i32>(fb::INT_BIT_WIDTH, bits, 0);
                let ty = fbb.end_table(start).as_union_value();
                (fb::TYPE_INT, ty, children)
            }
        };
        let start = fbb.start_table();
        fbb.push_slot_always(fb::FIELD_NAME, name);
        fbb.push_slot::<u8>(fb::FIELD_TYPE_TYPE, tag, 0);
        fbb.push_slot::<bool>(fb::FIELD_NULLABLE, c.nullable, false);
        fbb.push_slot_always(fb::FIELD_CHILDREN, children);
        fbb.push_slot_always(fb::FIELD_TYPE, ty);
        fields.push(fbb.end_table(start));
    }
    let fields = fbb.create_vector(&fields);
    let start = fbb.start_table();
    fbb.push_slot_always(fb::SCHEMA_FIELDS, fields);
    let schema = fbb.end_table(start).as_union_value();
    let start = fbb.start_table();
    fbb.push_slot::<i16>(fb::MESSAGE_VERSION, fb::VERSION_V5, fb::VERSION_V1);
    fbb.push_slot::<u8>(fb::MESSAGE_HEADER_TYPE, fb::HEADER_SCHEMA, 0);
    fbb.push_slot::<i64>(fb::MESSAGE_BODY_LENGTH, 0, 0);
    fbb.push_slot_always(fb::MESSAGE_HEADER, schema);
    let message = fbb.end_table(start);
    fbb.finish(message, None);
    fbb.finished_data().to_vec()
}

/// Standard base64 (RFC 4648 §4) with padding.
fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = u32::from(b[0]) << 16 | u32::from(b[1]) << 8 | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(char::from(ABC[(n >> (18 - 6 * k) & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use parquet::file::properties::EnabledStatistics;

    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> u64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            self.0 >> 33
        }
    }

    /// The table of `tools/arrow-fixtures` (every kind, nullable and not, with nulls),
    /// written in the same batches with the same properties.
    fn fixture_table(plain: bool) -> Vec<u8> {
        use Kind::*;
        let columns = [
            ("a", F64, false),
            ("b", F64, true),
            ("c", I64, false),
            ("d", U64, false),
            ("e", U64, true),
            ("f", U32, false),
            ("g", U8, false),
            ("h", Bool, false),
            ("i", Bool, true),
            ("j", Utf8, false),
            ("k", Utf8, true),
        ]
        .map(|(n, k, null)| Column::new(n, k, null));
        let mut props = WriterProperties::builder()
            .set_compression(parquet::basic::Compression::ZSTD(
                parquet::basic::ZstdLevel::default(),
            ))
            .set_max_row_group_size(300)
            .set_write_batch_size(128)
            .set_data_page_row_count_limit(200);
        if plain {
            props = props
                .set_statistics_enabled(EnabledStatistics::None)
                .set_offset_index_disabled(true)
                .set_dictionary_enabled(false);
        }
        let mut out = Vec::new();
        let mut table = Table::new(&mut out, columns.to_vec(), props).unwrap();
        let mut r = Lcg(7);
        let mut row = 0u64;
        for len in [200usize, 200, 200, 150] {
            let (mut a, mut b, mut c, mut d, mut e) = (vec![], vec![], vec![], vec![], vec![]);
            let (mut f, mut g, mut h, mut i, mut j, mut k) =
                (vec![], vec![], vec![], vec![], vec![], vec![]);
            for _ in 0..len {
                let x = r.next();
                a.push((x % 50) as f64 * 0.25 - 3.0);
                b.push((!row.is_multiple_of(3)).then(|| x as f64 / 7.0));
                c.push(x as i64 - (1 << 30));
                d.push(x.wrapping_mul(1 << 31));
                e.push((row % 5 != 1).then_some(x % 1000));
                f.push((x as u32).wrapping_mul(3));
                g.push((x % 4) as u8);
                h.push(x.is_multiple_of(2));
                i.push((row % 4 != 2).then_some(x.is_multiple_of(3)));
                j.push(ByteArray::from(["FORM", "AVOID", "HALT"][(x % 3) as usize]));
                k.push((row % 6 != 5).then(|| {
                    ByteArray::from(format!("{:016x}", x.wrapping_mul(0x9e3779b97f4a7c15)).as_str())
                }));
                row += 1;
            }
            table
                .write(&[
                    Values::F64(&a),
                    Values::F64Opt(&b),
                    Values::I64(&c),
                    Values::U64(&d),
                    Values::U64Opt(&e),
                    Values::U32(&f),
                    Values::U8(&g),
                    Values::Bool(&h),
                    Values::BoolOpt(&i),
                    Values::Utf8(&j),
                    Values::Utf8Opt(&k),
                ])
                .unwrap();
        }
        table.close().unwrap();
        out
    }

    fn assert_same_bytes(ours: &[u8], theirs: &[u8]) {
        let first = ours.iter().zip(theirs).position(|(a, b)| a != b);
        assert!(
            ours == theirs,
            "{} bytes against arrow-rs's {}, first difference at byte {first:?}",
            ours.len(),
            theirs.len()
        );
    }

    /// Byte for byte what arrow-rs 57's `ArrowWriter` writes for the same table:
    /// schema, Arrow schema key, row groups split where a batch overfills one, pages,
    /// dictionaries, statistics and page index (`tests/parquet/arrow_rs_default.parquet`).
    #[test]
    fn a_table_is_the_file_arrow_rs_writes() {
        let ours = fixture_table(false);
        let theirs = include_bytes!("../../tests/parquet/arrow_rs_default.parquet");
        assert_same_bytes(&ours, theirs);
    }

    /// The same without statistics, page index or dictionaries (how `runs.parquet` is
    /// written; `tests/parquet/arrow_rs_plain.parquet`).
    #[test]
    fn a_plain_table_is_the_file_arrow_rs_writes() {
        let ours = fixture_table(true);
        let theirs = include_bytes!("../../tests/parquet/arrow_rs_plain.parquet");
        assert_same_bytes(&ours, theirs);
    }

    #[test]
    fn a_batch_of_the_wrong_shape_is_an_error_naming_the_column() {
        let columns = vec![
            Column::new("x", Kind::F64, false),
            Column::new("n", Kind::U64, true),
        ];
        let mut table = Table::new(Vec::new(), columns, WriterProperties::builder()).unwrap();
        let e = table
            .write(&[Values::F64(&[1.0]), Values::U64(&[2])])
            .unwrap_err();
        assert!(e.to_string().contains("column 'n'"), "{e}");
        let e = table
            .write(&[Values::F64(&[1.0, 2.0]), Values::U64Opt(&[None])])
            .unwrap_err();
        assert!(e.to_string().contains("given 1 values"), "{e}");
    }

    #[test]
    fn base64_matches_rfc_4648_test_vectors() {
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), coded, "{plain:?}");
        }
    }
}
