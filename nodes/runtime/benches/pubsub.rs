//! JointState publish → receive through braco's runtime against raw zenoh, same run, same
//! layout: two sessions in one process, peer to peer over TCP loopback, ping-pong.
//!
//!     cargo bench -p braco-runtime --bench pubsub

use std::time::{Duration, Instant};

use braco_msgs::{Format, JointState, Message, Topic};
use braco_runtime::{Namespace, Node, NodeOptions, Queue, SessionConfig};
use criterion::{criterion_group, criterion_main, Criterion};

fn state() -> JointState {
    let names: Vec<String> = (1..=6).map(|i| format!("joint{i}")).collect();
    JointState { stamp: 1.0, name: names, position: vec![0.1; 6], velocity: vec![0.2; 6], effort: vec![0.3; 6] }
}

/// A raw zenoh ping publisher and pong subscriber on session `a`, with an echo on session
/// `b` that forwards the bytes, or (`reencode`) decodes and re-encodes the JointState first.
async fn raw_echo(
    a: &zenoh::Session,
    b: &zenoh::Session,
    prefix: &str,
    reencode: bool,
) -> (zenoh::pubsub::Publisher<'static>, zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>) {
    let p = a.declare_publisher(format!("{prefix}/ping")).await.unwrap();
    let s = a.declare_subscriber(format!("{prefix}/pong")).await.unwrap();
    let es = b.declare_subscriber(format!("{prefix}/ping")).await.unwrap();
    let ep = b.declare_publisher(format!("{prefix}/pong")).await.unwrap();
    tokio::spawn(async move {
        while let Ok(sample) = es.recv_async().await {
            let _ = if reencode {
                let m: JointState = postcard::from_bytes(&sample.payload().to_bytes()).unwrap();
                ep.put(postcard::to_stdvec(&m).unwrap()).await
            } else {
                ep.put(sample.payload().clone()).await
            };
        }
    });
    (p, s)
}

fn bench(c: &mut Criterion) {
    let rt = tokio::runtime::Runtime::new().unwrap();
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let (a, b) = rt.block_on(async {
        let a = SessionConfig { listen: vec![format!("tcp/127.0.0.1:{port}")], ..SessionConfig::loopback(&[]) }.open().await.unwrap();
        let b = SessionConfig::loopback(&[format!("tcp/127.0.0.1:{port}")]).open().await.unwrap();
        tokio::time::sleep(Duration::from_millis(500)).await;
        (a, b)
    });
    let ns = Namespace::new("bench").unwrap();
    let ping: Topic<JointState> = Topic::fixed("ping");
    let pong: Topic<JointState> = Topic::fixed("pong");
    let msg = state();
    let bytes = msg.encode(Format::Postcard);

    // braco: typed publisher/subscriber, decode and re-encode at the echo side.
    let (na, nb) = rt.block_on(async {
        (Node::new(&a, &ns, "a", NodeOptions::default()).await.unwrap(), Node::new(&b, &ns, "b", NodeOptions::default()).await.unwrap())
    });
    let (pub_ping, mut sub_pong) =
        rt.block_on(async { (na.publisher(&ping).await.unwrap(), na.subscriber(&pong, Queue::Fifo(1024)).await.unwrap()) });
    let (mut s, p) = rt.block_on(async { (nb.subscriber(&ping, Queue::Fifo(1024)).await.unwrap(), nb.publisher(&pong).await.unwrap()) });
    let echo = rt.spawn(async move {
        while let Ok(m) = s.recv().await {
            let _ = p.put(&m).await;
        }
    });
    // raw zenoh: the same bytes, no decoding.
    let (raw_pub, raw_sub) = rt.block_on(raw_echo(&a, &b, "raw", false));
    // raw zenoh + postcard by hand: what a hand-written node does to use the JointState.
    let (pc_pub, pc_sub) = rt.block_on(raw_echo(&a, &b, "pc", true));
    rt.block_on(async { tokio::time::sleep(Duration::from_millis(500)).await });

    // The machine is shared and noisy: besides criterion's numbers, interleave the variants
    // in short rounds and report the median of the per-round ratios. "raw+postcard" is raw
    // zenoh with the JointState decoded and re-encoded by hand, as a node without braco would.
    let time = |f: &mut dyn FnMut()| {
        let t = Instant::now();
        f();
        t.elapsed().as_secs_f64()
    };
    let (mut r_raw, mut r_pc, mut b_raw, mut b_pc) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for _ in 0..30 {
        let braco_rt = time(&mut || {
            rt.block_on(async {
                for _ in 0..50 {
                    pub_ping.put(&msg).await.unwrap();
                    sub_pong.recv().await.unwrap();
                }
            })
        });
        let raw_rt = time(&mut || {
            rt.block_on(async {
                for _ in 0..50 {
                    raw_pub.put(bytes.clone()).await.unwrap();
                    raw_sub.recv_async().await.unwrap();
                }
            })
        });
        let pc_rt = time(&mut || {
            rt.block_on(async {
                for _ in 0..50 {
                    pc_pub.put(postcard::to_stdvec(&msg).unwrap()).await.unwrap();
                    let s = pc_sub.recv_async().await.unwrap();
                    let _: JointState = postcard::from_bytes(&s.payload().to_bytes()).unwrap();
                }
            })
        });
        let braco_burst = time(&mut || {
            rt.block_on(async {
                for _ in 0..200 {
                    pub_ping.put(&msg).await.unwrap();
                }
                for _ in 0..200 {
                    sub_pong.recv().await.unwrap();
                }
            })
        });
        let raw_burst = time(&mut || {
            rt.block_on(async {
                for _ in 0..200 {
                    raw_pub.put(bytes.clone()).await.unwrap();
                }
                for _ in 0..200 {
                    raw_sub.recv_async().await.unwrap();
                }
            })
        });
        let pc_burst = time(&mut || {
            rt.block_on(async {
                for _ in 0..200 {
                    pc_pub.put(postcard::to_stdvec(&msg).unwrap()).await.unwrap();
                }
                for _ in 0..200 {
                    let s = pc_sub.recv_async().await.unwrap();
                    let _: JointState = postcard::from_bytes(&s.payload().to_bytes()).unwrap();
                }
            })
        });
        r_raw.push(braco_rt / raw_rt);
        r_pc.push(braco_rt / pc_rt);
        b_raw.push(raw_burst / braco_burst);
        b_pc.push(pc_burst / braco_burst);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!(
        "interleaved, median of 30 rounds: latency braco/raw = {:.3}x, braco/raw+postcard = {:.3}x; throughput braco/raw = {:.3}x, braco/raw+postcard = {:.3}x",
        median(&mut r_raw),
        median(&mut r_pc),
        median(&mut b_raw),
        median(&mut b_pc)
    );

    let mut g = c.benchmark_group("joint_state_round_trip");
    g.bench_function("braco", |bch| {
        bch.iter(|| {
            rt.block_on(async {
                pub_ping.put(&msg).await.unwrap();
                sub_pong.recv().await.unwrap()
            })
        })
    });
    g.bench_function("raw_zenoh", |bch| {
        bch.iter(|| {
            rt.block_on(async {
                raw_pub.put(bytes.clone()).await.unwrap();
                raw_sub.recv_async().await.unwrap()
            })
        })
    });
    g.finish();

    // Throughput: a burst of 200 messages (within every queue bound) echoed back messages, until the last arrives.
    let mut g = c.benchmark_group("joint_state_throughput_200");
    g.sample_size(10);
    g.bench_function("braco", |bch| {
        bch.iter_custom(|iters| {
            timed(iters, || {
                rt.block_on(async {
                    for _ in 0..200 {
                        pub_ping.put(&msg).await.unwrap();
                    }
                    for _ in 0..200 {
                        sub_pong.recv().await.unwrap();
                    }
                })
            })
        })
    });
    g.bench_function("raw_zenoh", |bch| {
        bch.iter_custom(|iters| {
            timed(iters, || {
                rt.block_on(async {
                    for _ in 0..200 {
                        raw_pub.put(bytes.clone()).await.unwrap();
                    }
                    for _ in 0..200 {
                        raw_sub.recv_async().await.unwrap();
                    }
                })
            })
        })
    });
    g.finish();
    echo.abort();
}

criterion_group!(benches, bench);
criterion_main!(benches);

/// The wall-clock time of `iters` runs of `burst`, for criterion's `iter_custom`.
fn timed(iters: u64, mut burst: impl FnMut()) -> Duration {
    let mut total = Duration::ZERO;
    for _ in 0..iters {
        let t = Instant::now();
        burst();
        total += t.elapsed();
    }
    total
}
