// Writes the arrow-rs fixtures for src/output/parquet.rs's byte-compatibility test.
use arrow_array::*;
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::file::properties::{EnabledStatistics, WriterProperties};
use std::sync::Arc;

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

fn main() {
    let schema = Arc::new(Schema::new(vec![
        Field::new("a", DataType::Float64, false),
        Field::new("b", DataType::Float64, true),
        Field::new("c", DataType::Int64, false),
        Field::new("d", DataType::UInt64, false),
        Field::new("e", DataType::UInt64, true),
        Field::new("f", DataType::UInt32, false),
        Field::new("g", DataType::UInt8, false),
        Field::new("h", DataType::Boolean, false),
        Field::new("i", DataType::Boolean, true),
        Field::new("j", DataType::Utf8, false),
        Field::new("k", DataType::Utf8, true),
    ]));
    for (name, plain) in [
        ("arrow_rs_default.parquet", false),
        ("arrow_rs_plain.parquet", true),
    ] {
        let mut b = WriterProperties::builder()
            .set_compression(parquet::basic::Compression::ZSTD(
                parquet::basic::ZstdLevel::default(),
            ))
            .set_max_row_group_size(300)
            .set_write_batch_size(128)
            .set_data_page_row_count_limit(200);
        if plain {
            b = b
                .set_statistics_enabled(EnabledStatistics::None)
                .set_offset_index_disabled(true)
                .set_dictionary_enabled(false);
        }
        let f = std::fs::File::create(name).unwrap(); // in the current directory
        let mut w = ArrowWriter::try_new(f, schema.clone(), Some(b.build())).unwrap();
        let mut r = Lcg(7);
        let mut row = 0u64;
        for len in [200usize, 200, 200, 150] {
            let mut a = vec![];
            let mut bb = vec![];
            let mut c = vec![];
            let mut d = vec![];
            let mut e = vec![];
            let mut f = vec![];
            let mut g = vec![];
            let mut h = vec![];
            let mut i = vec![];
            let mut j = vec![];
            let mut k = vec![];
            for _ in 0..len {
                let x = r.next();
                a.push((x % 50) as f64 * 0.25 - 3.0);
                bb.push((row % 3 != 0).then(|| x as f64 / 7.0));
                c.push(x as i64 - (1 << 30));
                d.push(x.wrapping_mul(1 << 31));
                e.push((row % 5 != 1).then_some(x % 1000));
                f.push((x as u32).wrapping_mul(3));
                g.push((x % 4) as u8);
                h.push(x % 2 == 0);
                i.push((row % 4 != 2).then_some(x % 3 == 0));
                j.push(["FORM", "AVOID", "HALT"][(x % 3) as usize].to_string());
                k.push(
                    (row % 6 != 5).then(|| format!("{:016x}", x.wrapping_mul(0x9e3779b97f4a7c15))),
                );
                row += 1;
            }
            let cols: Vec<ArrayRef> = vec![
                Arc::new(Float64Array::from(a)),
                Arc::new(Float64Array::from(bb)),
                Arc::new(Int64Array::from(c)),
                Arc::new(UInt64Array::from(d)),
                Arc::new(UInt64Array::from(e)),
                Arc::new(UInt32Array::from(f)),
                Arc::new(UInt8Array::from(g)),
                Arc::new(BooleanArray::from(h)),
                Arc::new(BooleanArray::from(i)),
                Arc::new(StringArray::from(j)),
                Arc::new(StringArray::from(k)),
            ];
            w.write(&RecordBatch::try_new(schema.clone(), cols).unwrap())
                .unwrap();
        }
        w.close().unwrap();
    }
}
