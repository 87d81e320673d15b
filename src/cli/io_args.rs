//! The options of the I/O system (`crate::io`) shared by `rpl run`, `rpl repl` and
//! `rpl pendant`: where TCP servers listen, which hosts a client may reach, the disk
//! sandbox; for `rpl run` also the record and the replay of a session.

use std::net::IpAddr;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::io::record::Replayer;
use crate::io::{IoOptions, IoSystem};

/// The network and disk options.
#[derive(Debug, Clone, clap::Args)]
pub struct IoArgs {
    /// The address TCP servers of the program listen on (default 127.0.0.1: this machine
    /// only); printed when a server opens
    #[arg(long, value_name = "ADDR")]
    pub listen: Option<IpAddr>,
    /// A host a program's TCP client may connect to, besides loopback ones (a name as the
    /// program writes it, an address, or `*` for any); repeatable
    #[arg(long = "allow-connect", value_name = "HOST")]
    pub allow_connect: Vec<String>,
    /// The directory DISK> and NFS> file specifications are kept in (default: `disk/` next to
    /// the first program file, created on first use); nothing outside it is reachable
    #[arg(long, value_name = "DIR")]
    pub disk: Option<PathBuf>,
}

impl IoArgs {
    /// The I/O options, announcements printed on stderr as `rpl: unit N: ...`.
    pub fn options(&self, first_file: Option<&Path>) -> IoOptions {
        let disk = match (&self.disk, first_file) {
            (Some(disk), _) => disk.clone(),
            (None, Some(file)) => file
                .parent()
                .filter(|p| !p.as_os_str().is_empty())
                .map_or_else(|| PathBuf::from("disk"), |dir| dir.join("disk")),
            (None, None) => PathBuf::from("disk"),
        };
        let mut options = IoOptions {
            disk,
            allow_connect: self.allow_connect.clone(),
            notify: Some(Arc::new(|text: &str| {
                use std::io::Write;
                let mut stderr = std::io::stderr().lock();
                let _ = writeln!(stderr, "rpl: {text}");
                let _ = stderr.flush();
            })),
            ..IoOptions::default()
        };
        if let Some(listen) = self.listen {
            options.listen = listen;
        }
        options
    }

    /// [`IoArgs::options`] as an I/O system.
    pub fn system(&self, first_file: Option<&Path>) -> IoSystem {
        IoSystem::new(self.options(first_file))
    }
}

/// Parses the record `text` of the file `path` for `--replay-io` (read through
/// [`crate::fsutil::read_text`], as every input is); the error is the message to print (exit
/// status 2).
pub fn parse_replay(path: &Path, text: &str, dt: f64) -> Result<Replayer, String> {
    let replay = Replayer::parse(text)
        .map_err(|(line, message)| format!("{}:{line}: {message}", path.display()))?;
    if (replay.dt - dt).abs() > 1e-12 {
        return Err(format!(
            "{} was recorded with a control period of {} s; run with --dt {}",
            path.display(),
            crate::numtext::Num(replay.dt),
            crate::numtext::Num(replay.dt)
        ));
    }
    Ok(replay)
}

/// The period hook of a front-end that does not follow the wall clock by itself (the scripted
/// monitor, `rpl repl --fast`, a headless pendant script): while a TCP unit is open the
/// control period is paced to the wall clock, as in `rpl run`, so a program waiting on a
/// socket does not run ahead of its client; without one, as fast as possible.
pub fn network_pacing(dt: f64) -> Box<dyn FnMut(u64, bool)> {
    let mut pacer = crate::sim::Pacer::new(dt);
    Box::new(move |tick, network| {
        if network {
            pacer.pace(tick);
        } else {
            pacer.suspend();
        }
    })
}
