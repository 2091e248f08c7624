//! `braco-ros2-bridge CONFIG.json5`: Eclipse Zenoh's ROS 2 bridge, the `zenoh-plugin-ros2dds`
//! crate, started in a Zenoh runtime of its own, as Zenoh's `zenoh-bridge-ros2dds` does.
//!
//! Why this file: the `zenoh-bridge-ros2dds` binary is only in the plugin's repository, whose
//! workspace pins Zenoh's git `main`; the plugin itself is on crates.io at the same version as
//! braco's Zenoh (1.10.2). The configuration is the bridge's own JSON5 (a Zenoh configuration
//! with a `plugins.ros2dds` section, as `zenoh-bridge-ros2dds -c FILE` reads it), so what a
//! test proves here holds for the released bridge with the same file.

use zenoh::config::Config;
use zenoh::internal::plugins::PluginsManager;
use zenoh::internal::runtime::RuntimeBuilder;

#[tokio::main]
async fn main() {
    zenoh::init_log_from_env_or("z=info");
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: braco-ros2-bridge CONFIG.json5  (a Zenoh config with a plugins.ros2dds section)");
        std::process::exit(2);
    };
    let mut config = match Config::from_file(&path) {
        Ok(config) => config,
        Err(e) => {
            eprintln!("braco-ros2-bridge: cannot read {path}: {e}");
            std::process::exit(2);
        }
    };
    // As the released bridge does: publications are timestamped (the plugin's caches of
    // transient-local topics need it), and plugins may be started.
    let settings = [
        ("timestamping/enabled", "true"),
        ("plugins_loading/enabled", "true"),
        ("adminspace/enabled", "true"),
    ];
    for (key, value) in settings {
        if let Err(e) = config.insert_json5(key, value) {
            eprintln!("braco-ros2-bridge: cannot set {key} in {path}: {e}");
            std::process::exit(2);
        }
    }
    let mut plugins = PluginsManager::static_plugins_only();
    plugins.declare_static_plugin::<zenoh_plugin_ros2dds::ROS2Plugin, &str>("ros2dds", true);
    let mut runtime = match RuntimeBuilder::new(config).plugins_manager(plugins).build().await {
        Ok(runtime) => runtime,
        Err(e) => {
            eprintln!("braco-ros2-bridge: cannot start Zenoh: {e}");
            std::process::exit(1);
        }
    };
    if let Err(e) = runtime.start().await {
        eprintln!("braco-ros2-bridge: cannot start Zenoh: {e}");
        std::process::exit(1);
    }
    println!("braco-ros2-bridge: running, zid {}", runtime.zid());
    futures::future::pending::<()>().await;
}
