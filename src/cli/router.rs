//! `braco router`: Zenoh's own router, embedded (a session in router mode).

use super::ConnectArgs;

#[derive(clap::Args)]
pub(super) struct RouterArgs {
    #[command(flatten)]
    pub connect: ConnectArgs,
}

/// Runs until Ctrl-C. Example: `braco router --listen tcp/0.0.0.0:7447`
pub(super) async fn run(mut args: RouterArgs) -> anyhow::Result<()> {
    args.connect.mode = Some(braco_runtime::Mode::Router);
    if args.connect.listen.is_empty() && args.connect.config.is_none() {
        args.connect.listen = vec!["tcp/0.0.0.0:7447".into()];
    }
    let shutdown = braco_runtime::shutdown_signal();
    let session = args.connect.open().await?;
    let listen =
        if args.connect.listen.is_empty() { "the endpoints of the config file".to_string() } else { args.connect.listen.join(", ") };
    println!("braco router {} listening on {listen}", session.zid());
    if args.connect.config.is_some() {
        println!("nodes join with their own configuration file: --config <name>.json5");
    } else {
        println!("nodes join with: --mode client --connect tcp/<this machine's address>:7447");
    }
    shutdown.await;
    println!("router stopping");
    braco_runtime::close(&session).await;
    Ok(())
}
