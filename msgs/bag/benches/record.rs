//! What a recording costs per message: the ROS 2 format (decode braco's postcard, convert,
//! CDR, MCAP) against braco's own (the payload copied into MCAP), in the same run.
//!
//! `cargo bench -p braco-bag --bench record`

use std::hint::black_box;

use braco_bag::{Format, Writer};
use braco_msgs::{Format as Wire, JointState, LinkPoses, Message, Pose};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

/// Messages written per iteration: one file each.
const BATCH: u64 = 1000;

fn bench(c: &mut Criterion) {
    let names: Vec<String> = (1..=6).map(|i| format!("joint_{i}")).collect();
    let state = JointState {
        stamp: 12.345,
        name: names.clone(),
        position: vec![0.1, -0.2, 0.3, -0.4, 0.5, -0.6],
        velocity: vec![0.01; 6],
        effort: vec![1.5; 6],
    };
    let tf = LinkPoses { stamp: 12.345, name: names, pose: vec![Pose::default(); 6] };
    let samples = [
        ("ur5/joint_states", Wire::Postcard.encoding("JointState"), state.encode(Wire::Postcard)),
        ("ur5/tf", Wire::Postcard.encoding("LinkPoses"), tf.encode(Wire::Postcard)),
    ];
    let dir = std::env::temp_dir().join(format!("braco-bench-bag-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut group = c.benchmark_group("record");
    group.throughput(Throughput::Elements(BATCH));
    for (label, format) in [("ros2", Format::Ros2), ("braco", Format::Braco)] {
        for (key, encoding, payload) in &samples {
            let leaf = key.rsplit('/').next().unwrap_or(key);
            group.bench_function(format!("{label}/{leaf}"), |b| {
                b.iter(|| {
                    let mut w = Writer::create(&dir.join(format!("{label}.mcap")), format, "ur5").unwrap();
                    for t in 0..BATCH {
                        w.write(key, encoding, black_box(payload), t).unwrap();
                    }
                    w.finish().unwrap()
                })
            });
        }
    }
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
