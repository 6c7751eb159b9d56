//! One writer per output: `OUT.h5.lock`, held (flock) for the whole of a `run` or `merge`, and
//! taken before any job. Its text names the holder (host, pid, since when, the command) and its
//! heartbeat (rewritten every [`HEARTBEAT`], and when a job starts, with the jobs in flight), which `fibersweep status`
//! reads without the lock.
//!
//! On one host the flock decides: the kernel releases it when the holder dies, however it dies, so
//! a lock left by a dead process is taken over (with a message). Across hosts on a shared file
//! system flock may not be shared, so a lock naming another host is also respected while its
//! heartbeat is younger than [`STALE`], and taken over once it is older.

use anyhow::{bail, Context, Result};
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::os::unix::fs::MetadataExt;
use std::os::unix::io::AsRawFd;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// How often the holder rewrites its heartbeat.
pub const HEARTBEAT: Duration = Duration::from_secs(5);
/// How soon the holder rewrites its heartbeat when a job starts that the lock does not name.
pub const CHANGED: Duration = Duration::from_secs(1);
/// A heartbeat older than this, from another host, is a dead holder's.
pub const STALE: Duration = Duration::from_secs(120);

const FIRST_LINE: &str = "fibersweep writer lock";

/// The lock of a results file.
pub fn path_for(results: &Path) -> PathBuf {
    let mut name = results.as_os_str().to_owned();
    name.push(".lock");
    PathBuf::from(name)
}

/// Who holds (or held) a lock, as its file says.
#[derive(Clone, Debug, PartialEq)]
pub struct Holder {
    /// The host name.
    pub host: String,
    /// The process id on that host.
    pub pid: u32,
    /// When it took the lock (RFC 3339).
    pub since: String,
    /// Its command line.
    pub command: String,
    /// When it last wrote its heartbeat (Unix seconds).
    pub heartbeat: u64,
    /// The jobs it was running then.
    pub in_flight: Vec<u64>,
}

impl Holder {
    fn text(&self) -> String {
        let in_flight = self.in_flight.iter().map(u64::to_string).collect::<Vec<_>>().join(" ");
        format!(
            "{FIRST_LINE}\nhost = {}\npid = {}\nsince = {}\ncommand = {}\nheartbeat = {}\nin_flight = {in_flight}\n",
            self.host, self.pid, self.since, self.command, self.heartbeat
        )
    }

    fn parse(text: &str) -> Option<Holder> {
        let mut lines = text.lines();
        (lines.next()? == FIRST_LINE).then_some(())?;
        let mut field = |name: &str| lines.next()?.strip_prefix(name)?.strip_prefix(" = ").map(str::to_string);
        let (host, pid, since, command, heartbeat, in_flight) =
            (field("host")?, field("pid")?, field("since")?, field("command")?, field("heartbeat")?, field("in_flight")?);
        Some(Holder {
            host,
            pid: pid.parse().ok()?,
            since,
            command,
            heartbeat: heartbeat.parse().ok()?,
            in_flight: in_flight.split_whitespace().map(|s| s.parse().ok()).collect::<Option<_>>()?,
        })
    }

    /// Seconds since its last heartbeat (0 for one from the future: another host's clock).
    pub fn heartbeat_age(&self) -> u64 {
        unix_now().saturating_sub(self.heartbeat)
    }

    /// Whether the holder still runs: on this host, whether its process exists; on another, whether
    /// its heartbeat is younger than [`STALE`].
    pub fn alive(&self) -> bool {
        if self.host == host_name() {
            // SAFETY: signal 0 only asks whether the process exists.
            return unsafe { libc::kill(self.pid as libc::pid_t, 0) } == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM);
        }
        self.heartbeat_age() < STALE.as_secs()
    }

    /// "pid 123 on host since …", for messages.
    pub fn describe(&self) -> String {
        format!("pid {} on {} since {} ({}), heartbeat {} s ago", self.pid, self.host, self.since, self.command, self.heartbeat_age())
    }
}

fn unix_now() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs())
}

/// This machine's host name.
pub fn host_name() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: the buffer is writable for its length; gethostname NUL-terminates within it or fails.
    let ok = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) } == 0;
    let end = buf.iter().position(|&b| b == 0).unwrap_or(0);
    if ok && end > 0 {
        String::from_utf8_lossy(&buf[..end]).into_owned()
    } else {
        "unknown".into()
    }
}

/// The holder's lock file as it stands, if there is one to read (for `fibersweep status`).
pub fn read(results: &Path) -> Option<Holder> {
    File::open(path_for(results)).and_then(|mut f| read_text(&mut f)).ok().and_then(|t| Holder::parse(&t))
}

/// A lock file's text, at most [`MAX_TEXT`] bytes of it (a lock is a few lines; bytes that are not
/// UTF-8 are damage, read as U+FFFD so that they cannot be parsed as a holder).
fn read_text(file: &mut File) -> std::io::Result<String> {
    let mut bytes = Vec::new();
    file.take(MAX_TEXT).read_to_end(&mut bytes)?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// The most of a lock file that is read.
const MAX_TEXT: u64 = 64 * 1024;

/// A held lock; dropping it (or [`WriterLock::release`]) removes the file and releases the lock.
pub struct WriterLock {
    file: File,
    path: PathBuf,
    holder: Holder,
    last_beat: Instant,
}

fn flock_exclusive(file: &File) -> std::io::Result<bool> {
    // SAFETY: flock on a file descriptor we own; no memory is passed.
    if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } == 0 {
        return Ok(true);
    }
    let e = std::io::Error::last_os_error();
    match e.raw_os_error() {
        Some(libc::EWOULDBLOCK) => Ok(false),
        _ => Err(e),
    }
}

impl WriterLock {
    /// Take the lock of `results` for `command`, before any work; refused while another live
    /// process holds it. Returns the lock and, when it took over a dead holder's, what it says.
    pub fn acquire(results: &Path, command: &str) -> Result<(WriterLock, Option<String>)> {
        let path = path_for(results);
        let refused = |holder: Option<Holder>, why: &str| -> anyhow::Error {
            let who = holder.map_or("another fibersweep (its lock names no holder yet)".into(), |h| h.describe());
            anyhow::anyhow!(
                "{}: another fibersweep is writing it{why}: {who}; `fibersweep status {}` shows its progress (one writer per output: wait for it, or choose another -o)",
                results.display(),
                results.display()
            )
        };
        loop {
            let mut file = OpenOptions::new().read(true).write(true).create(true).truncate(false).open(&path).map_err(|e| match e.kind() {
                std::io::ErrorKind::PermissionDenied => {
                    anyhow::anyhow!("{}: cannot write in this directory ({e}): expected an output in a directory this user may write", results.display())
                }
                _ => anyhow::Error::new(e).context(format!("{}: cannot open the lock", path.display())),
            })?;
            if !flock_exclusive(&file).with_context(|| format!("{}: cannot lock", path.display()))? {
                return Err(refused(read_text(&mut file).ok().and_then(|t| Holder::parse(&t)), ""));
            }
            // The file may have been removed (its holder finishing) between our open and our
            // flock: then the lock we hold is on a file no one else will open. Start again.
            let (held, named) = (file.metadata()?, std::fs::metadata(&path));
            if !named.is_ok_and(|m| m.ino() == held.ino() && m.dev() == held.dev()) {
                continue;
            }
            let text = read_text(&mut file).with_context(|| format!("{}: cannot read the lock", path.display()))?;
            let me = Holder {
                host: host_name(),
                pid: std::process::id(),
                since: humantime::format_rfc3339_seconds(SystemTime::now()).to_string(),
                command: command.replace('\n', " "),
                heartbeat: unix_now(),
                in_flight: Vec::new(),
            };
            let takeover = match Holder::parse(&text) {
                None if text.is_empty() => None,
                // Not a lock's text (damage, another program's file): it cannot say who holds it, so
                // its last change stands for a heartbeat.
                None => {
                    let age = file.metadata().ok().and_then(|m| m.modified().ok()).and_then(|t| t.elapsed().ok()).map_or(0, |d| d.as_secs());
                    if age < STALE.as_secs() {
                        bail!(
                            "{}: the lock cannot be read (it is not a fibersweep lock's text) and changed {age} s ago: taken over as stale once it is {} s old; remove it if no fibersweep writes {}",
                            path.display(),
                            STALE.as_secs(),
                            results.display()
                        );
                    }
                    Some(format!("{}: took over a lock that could not be read (unchanged for {age} s: stale)", results.display()))
                }
                Some(old) if old.host != me.host && old.heartbeat_age() < STALE.as_secs() => {
                    return Err(refused(Some(old), &format!(" from another host (its lock is taken over once its heartbeat is {} s old)", STALE.as_secs())))
                }
                Some(old) if old.host != me.host => Some(format!("{}: took over the lock of {}: its heartbeat stopped", results.display(), old.describe())),
                Some(old) => Some(format!("{}: took over the lock of {}: that process is gone", results.display(), old.describe())),
            };
            let mut lock = WriterLock { file, path, holder: me, last_beat: Instant::now() };
            lock.write().with_context(|| format!("{}: cannot write the lock", lock.path.display()))?;
            return Ok((lock, takeover));
        }
    }

    fn write(&mut self) -> std::io::Result<()> {
        let text = self.holder.text();
        self.file.seek(SeekFrom::Start(0))?;
        self.file.write_all(text.as_bytes())?;
        self.file.set_len(text.len() as u64)?;
        self.file.flush()
    }

    /// Rewrite the heartbeat with the jobs then in flight, once [`HEARTBEAT`] has passed since the
    /// last, or sooner (after [`CHANGED`]) when a job has started that the lock does not name, so
    /// that `status` names the jobs of a run that just started. (A job that ended is not cause
    /// enough: between one job's end and the next one's start the worker holds none, and the lock
    /// would say "none" for a second of every job.) One that cannot be written only hides this
    /// run from `status`: its error is dropped.
    pub fn beat_when_due(&mut self, in_flight: impl FnOnce() -> Vec<u64>) {
        let since = self.last_beat.elapsed();
        if since < CHANGED {
            return;
        }
        let jobs = in_flight();
        if since >= HEARTBEAT || jobs.iter().any(|j| !self.holder.in_flight.contains(j)) {
            self.last_beat = Instant::now();
            (self.holder.heartbeat, self.holder.in_flight) = (unix_now(), jobs);
            let _ = self.write();
        }
    }

    /// Remove the lock file, for a process about to exit without unwinding (the flock goes with
    /// the process). Removed while still held, and only if the path still names our file, so no
    /// other writer's lock is ever removed.
    pub fn release(&mut self) {
        let ours = |m: std::fs::Metadata| self.file.metadata().is_ok_and(|h| h.ino() == m.ino() && h.dev() == m.dev());
        if std::fs::metadata(&self.path).is_ok_and(ours) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

impl Drop for WriterLock {
    fn drop(&mut self) {
        self.release();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_holder_reads_back_from_its_text() {
        let h = Holder {
            host: "node7".into(),
            pid: 42,
            since: "2026-12-18T01:00:00Z".into(),
            command: "fibersweep run s.toml".into(),
            heartbeat: 1_766_000_000,
            in_flight: vec![3, 17],
        };
        assert_eq!(Holder::parse(&h.text()), Some(h.clone()));
        assert_eq!(Holder::parse(&Holder { in_flight: vec![], ..h.clone() }.text()).map(|h| h.in_flight), Some(vec![]));
        assert_eq!(Holder::parse("fibersweep writer lock\nhost = x\n"), None, "a lock cut short names no holder");
    }

    #[test]
    fn a_second_writer_is_refused_and_a_released_lock_is_free() {
        let dir = std::env::temp_dir().join(format!("fibersweep-lock-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("x.h5");
        let (first, takeover) = WriterLock::acquire(&out, "first").unwrap();
        assert!(takeover.is_none());
        let e = WriterLock::acquire(&out, "second").err().expect("refused").to_string();
        assert!(e.contains(&format!("pid {}", std::process::id())) && e.contains("first") && e.contains("fibersweep status"), "{e}");
        assert_eq!(read(&out).map(|h| h.command), Some("first".into()));
        drop(first);
        assert!(!path_for(&out).exists(), "released: the file is gone");
        let (_again, takeover) = WriterLock::acquire(&out, "third").unwrap();
        assert!(takeover.is_none());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_dead_holder_s_lock_is_taken_over_and_another_host_s_fresh_one_is_not() {
        let dir = std::env::temp_dir().join(format!("fibersweep-lock-dead-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("x.h5");
        let dead = Holder { host: host_name(), pid: 999_999, since: "then".into(), command: "old".into(), heartbeat: unix_now(), in_flight: vec![1] };
        std::fs::write(path_for(&out), dead.text()).unwrap();
        let (lock, takeover) = WriterLock::acquire(&out, "new").unwrap();
        assert!(takeover.is_some_and(|m| m.contains("pid 999999") && m.contains("gone")));
        drop(lock);
        let remote = Holder { host: "elsewhere".into(), ..dead.clone() };
        std::fs::write(path_for(&out), remote.text()).unwrap();
        assert!(WriterLock::acquire(&out, "new").err().expect("refused").to_string().contains("from another host"));
        let silent = Holder { heartbeat: unix_now() - STALE.as_secs() - 1, ..remote };
        std::fs::write(path_for(&out), silent.text()).unwrap();
        let (_lock, takeover) = WriterLock::acquire(&out, "new").unwrap();
        assert!(takeover.is_some_and(|m| m.contains("heartbeat stopped")));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
