//! Hardware in the loop: the controller on an emulated Cortex-M board, the
//! world here. Each [`BoardLink`] is one QEMU process running the
//! firmware's `control-loop` image, its UART connected to a TCP socket on
//! 127.0.0.1; the episode loop ([`crate::engine::episode::drive`]) sends it one link
//! frame per control period ([`intent_core::link`]) and integrates the
//! answer. [`Boards`] is a pool of links, one per worker thread, so a study
//! runs on the board through the same runner as in-process.

use crate::engine::episode::{ControlLink, Episode, LinkPool};
use crate::engine::outcome::Outcome;
use anyhow::{Context, Result, anyhow, bail};
use intent_core::arm::Arm;
use intent_core::frame::{FrameBuffer, decode_frame, encode_frame};
use intent_core::link::{BoardFrame, HostFrame, LoopReport};
use intent_core::trace::{TraceHeader, TraceRobot, TraceState};
use intent_core::{Command, Kinematics, PointRobot, Real, TickOutput};
use serde::Serialize;
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command as Process, Stdio};
use std::sync::{Condvar, Mutex};
use std::time::{Duration, Instant};

/// A kinematics model the firmware knows: how it is named in a start frame
/// and how its state travels.
pub trait TraceModel<R: Real>: Kinematics<R> {
    /// The model's name on the wire.
    fn robot(&self) -> TraceRobot;
    /// A state as the wire carries it.
    fn trace_state(state: &Self::State) -> TraceState<R>;
}

impl<R: Real> TraceModel<R> for PointRobot {
    fn robot(&self) -> TraceRobot {
        TraceRobot::Point(self.space)
    }
    fn trace_state(state: &Self::State) -> TraceState<R> {
        TraceState::Pose(*state)
    }
}

/// The arm the firmware builds is the MICO ([`intent_core::arm::mico`]).
impl<R: Real> TraceModel<R> for Arm<R, 6> {
    fn robot(&self) -> TraceRobot {
        TraceRobot::Mico
    }
    fn trace_state(state: &Self::State) -> TraceState<R> {
        let mut q = [R::zero(); 6];
        q.copy_from_slice(state.as_slice());
        TraceState::Joints(q)
    }
}

/// The start frame's header of an episode.
pub fn header<R: Real, K: TraceModel<R> + Clone>(
    id: u16,
    ep: &Episode<R, K>,
    ticks: u16,
) -> TraceHeader<R> {
    TraceHeader {
        id,
        robot: ep.kinematics.robot(),
        config: ep.config,
        goals: ep.goals.clone(),
        modes: ep.modes.clone(),
        initial_mode: ep.initial_mode as u8,
        start: K::trace_state(&ep.start),
        ticks,
    }
}

/// One message as a frame's bytes (the host's buffers are generous: the
/// largest frame, an f64 arm header, is under 1 KiB).
pub fn frame_bytes<T: Serialize>(message: &T) -> Result<Vec<u8>> {
    let (mut plain, mut out) = (vec![0u8; 4096], vec![0u8; 4200]);
    let n = encode_frame(message, &mut plain, &mut out)
        .map_err(|e| anyhow!("encoding a frame: {e}"))?
        .len();
    out.truncate(n);
    Ok(out)
}

/// The emulated boards: a QEMU machine per Cortex-M core.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Target {
    /// Cortex-M0, no FPU: the BBC micro:bit (nRF51822), 16 KiB RAM.
    M0,
    /// Cortex-M3, no FPU: the TI Stellaris lm3s6965evb.
    M3,
    /// Cortex-M4F: ARM's MPS2 with the AN386 image.
    M4f,
}

impl Target {
    /// The Rust target triple of its image.
    pub fn triple(self) -> &'static str {
        match self {
            Self::M0 => "thumbv6m-none-eabi",
            Self::M3 => "thumbv7m-none-eabi",
            Self::M4f => "thumbv7em-none-eabihf",
        }
    }
    /// QEMU's `-machine`.
    pub fn machine(self) -> &'static str {
        match self {
            Self::M0 => "microbit",
            Self::M3 => "lm3s6965evb",
            Self::M4f => "mps2-an386",
        }
    }
    /// QEMU's `-cpu`.
    pub fn cpu(self) -> &'static str {
        match self {
            Self::M0 => "cortex-m0",
            Self::M3 => "cortex-m3",
            Self::M4f => "cortex-m4",
        }
    }
    /// The UART the link uses.
    pub fn uart(self) -> &'static str {
        match self {
            Self::M0 => "nRF51 UART0",
            Self::M3 => "PL011 UART0",
            Self::M4f => "CMSDK APB UART0",
        }
    }
    /// Where `cargo build --release` puts its control-loop image.
    pub fn default_image(self) -> PathBuf {
        PathBuf::from(format!("target/{}/release/control-loop", self.triple()))
    }
    /// The command that builds that image.
    pub fn build_command(self) -> String {
        format!(
            "cargo build --release -p firmware-example --bin control-loop --target {}",
            self.triple()
        )
    }
}

/// Projection steps per tick of mode selection on the boards: the
/// firmware's `SELECTION_BUDGET` (a test checks they agree), sized so that
/// no tick of its stress scenario exceeds 1 ms at 168 MHz on the M4F.
pub const SELECTION_BUDGET: u32 = 10;

/// QEMU's instruction counting: one instruction is 2^5 ns of virtual time,
/// and an idle core (in `wfi`) jumps to the next timer event at once, so the
/// 100 ms periods cost no real time and every count is deterministic.
pub const ICOUNT: &str = "shift=5,sleep=off";

/// How long a board may take to answer one frame before the run fails.
const ANSWER_TIMEOUT: Duration = Duration::from_secs(60);

/// One QEMU process running the control-loop image, and its UART.
#[derive(Debug)]
pub struct BoardLink {
    qemu: Child,
    stream: TcpStream,
    incoming: Box<FrameBuffer<4096>>,
    pending: std::collections::VecDeque<u8>,
    runs: u16,
}

/// The one line a missing QEMU gets.
pub const INSTALL_QEMU: &str = "qemu-system-arm is not installed: install it with `apt-get install qemu-system-arm` (Debian, Ubuntu) or `brew install qemu` (macOS)";

impl BoardLink {
    /// Starts QEMU on `image` and waits for its UART to connect.
    pub fn start(target: Target, image: &Path) -> Result<Self> {
        let listener = TcpListener::bind("127.0.0.1:0").context("opening a local TCP port")?;
        let port = listener.local_addr()?.port();
        let mut qemu = crate::board::reaper::spawn(
            Process::new("qemu-system-arm")
                .args(["-machine", target.machine(), "-cpu", target.cpu()])
                .args(["-icount", ICOUNT, "-nographic", "-monitor", "none"])
                .args(["-serial", &format!("tcp:127.0.0.1:{port},nodelay=on")])
                .args(["-semihosting-config", "enable=on,target=native"])
                .arg("-kernel")
                .arg(image)
                .stdin(Stdio::null())
                .stdout(Stdio::null())
                .stderr(Stdio::piped()),
        )
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => anyhow!(INSTALL_QEMU),
            _ => anyhow!("cannot start qemu-system-arm: {e}"),
        })?;
        listener.set_nonblocking(true)?;
        let deadline = Instant::now() + Duration::from_secs(20);
        let stream = loop {
            match listener.accept() {
                Ok((s, _)) => break s,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                    if let Some(status) = qemu.try_wait()? {
                        let mut err = String::new();
                        if let Some(mut s) = qemu.stderr.take() {
                            let _ = s.read_to_string(&mut err);
                        }
                        bail!(
                            "qemu-system-arm exited ({status}) before its UART connected: {}",
                            err.lines().next().unwrap_or("no message")
                        );
                    }
                    if Instant::now() > deadline {
                        let _ = qemu.kill();
                        bail!("qemu-system-arm did not connect its UART within 20 s");
                    }
                    std::thread::sleep(Duration::from_millis(5));
                }
                Err(e) => return Err(e).context("waiting for QEMU's UART"),
            }
        };
        stream.set_nonblocking(false)?;
        stream.set_nodelay(true)?;
        stream.set_read_timeout(Some(ANSWER_TIMEOUT))?;
        Ok(Self {
            qemu,
            stream,
            incoming: Box::new(FrameBuffer::new()),
            pending: std::collections::VecDeque::new(),
            runs: 0,
        })
    }

    /// Sends one frame's bytes and returns the board's answer.
    pub fn exchange(&mut self, bytes: &[u8]) -> Result<BoardFrame<f32>> {
        self.stream
            .write_all(bytes)
            .context("writing to the board's UART")?;
        loop {
            while let Some(b) = self.pending.pop_front() {
                if let Some(frame) = self.incoming.push(b) {
                    let frame = frame.map_err(|e| anyhow!("the board's answer: {e}"))?;
                    return decode_frame::<BoardFrame<f32>>(frame)
                        .map_err(|e| anyhow!("the board's answer: {e}"));
                }
            }
            let mut buf = [0u8; 512];
            let n = match self.stream.read(&mut buf) {
                Ok(0) => bail!("the board closed its UART ({})", self.qemu_status()),
                Err(e) if e.kind() == std::io::ErrorKind::ConnectionReset => {
                    bail!("the board's UART reset ({})", self.qemu_status())
                }
                Ok(n) => n,
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    bail!("the board did not answer within {ANSWER_TIMEOUT:?}")
                }
                Err(e) => return Err(e).context("reading the board's UART"),
            };
            self.pending.extend(&buf[..n]);
        }
    }

    /// Sends one message and returns the answer.
    pub fn request(&mut self, message: &HostFrame<f32>) -> Result<BoardFrame<f32>> {
        self.exchange(&frame_bytes(message)?)
    }

    /// The loop's counters.
    pub fn report(&mut self) -> Result<LoopReport> {
        match self.request(&HostFrame::Report)? {
            BoardFrame::Report(r) => Ok(r),
            other => bail!("the board answered a report request with {other:?}"),
        }
    }

    /// How QEMU ended, with its own first line of complaint: waits up to
    /// a second for it to exit after its UART went away.
    fn qemu_status(&mut self) -> String {
        let deadline = Instant::now() + Duration::from_secs(1);
        loop {
            match self.qemu.try_wait() {
                Ok(Some(s)) => {
                    let mut err = String::new();
                    if let Some(mut e) = self.qemu.stderr.take() {
                        let _ = e.read_to_string(&mut err);
                    }
                    return match err.lines().find(|l| !l.trim().is_empty()) {
                        Some(line) => format!("qemu {s}: {}", line.trim()),
                        None => format!("qemu {s}"),
                    };
                }
                Ok(None) if Instant::now() < deadline => {
                    std::thread::sleep(Duration::from_millis(10));
                }
                _ => return "qemu still running".into(),
            }
        }
    }
}

impl Drop for BoardLink {
    fn drop(&mut self) {
        let _ = self.qemu.kill();
        let _ = self.qemu.wait();
        crate::board::reaper::forget(self.qemu.id());
    }
}

impl<K: TraceModel<f32> + Clone> ControlLink<f32, K> for BoardLink {
    fn start(&mut self, ep: &Episode<f32, K>) -> Result<()> {
        let id = self.runs;
        self.runs = self.runs.wrapping_add(1);
        match self.request(&HostFrame::Start(header(id, ep, 0)))? {
            BoardFrame::Started { id: got } if got == id => Ok(()),
            BoardFrame::Error(e) => bail!("the board refused the run: {e}"),
            other => bail!("the board answered a start frame with {other:?}"),
        }
    }

    fn tick(&mut self, user: &Command<f32>, state: &K::State) -> Result<TickOutput<f32>> {
        let message = HostFrame::Tick {
            user: *user,
            state: K::trace_state(state),
        };
        match self.request(&message)? {
            BoardFrame::Output(out) => Ok(out),
            BoardFrame::Error(e) => bail!("the board rejected the tick: {e}"),
            other => bail!("the board answered a tick with {other:?}"),
        }
    }

    fn request_switch(&mut self) -> Result<usize> {
        match self.request(&HostFrame::Switch)? {
            BoardFrame::Switched { mode } => Ok(usize::from(mode)),
            BoardFrame::Error(e) => bail!("the board refused the mode button: {e}"),
            other => bail!("the board answered the mode button with {other:?}"),
        }
    }
}

impl<K: TraceModel<f32> + Clone> LinkPool<K> for Boards {
    fn lend(
        &self,
        f: &mut dyn FnMut(&mut dyn ControlLink<f32, K>) -> Result<Outcome>,
    ) -> Result<Outcome> {
        self.with_link(|link| f(link))
    }

    fn describe(&self) -> String {
        format!(
            "an emulated {} ({}, QEMU `{}`), fed over its {}",
            self.target.cpu(),
            self.target.triple(),
            self.target.machine(),
            self.target.uart()
        )
    }
}

/// Checks that `image` is an ELF executable for `target`'s core: 32-bit,
/// little-endian, ARM, and hard-float exactly when the core has an FPU
/// (the ABI flag of the image's `e_flags`).
pub fn check_image(target: Target, image: &Path) -> Result<()> {
    const EM_ARM: u16 = 40;
    const ET_EXEC: u16 = 2;
    const EF_ARM_ABI_FLOAT_HARD: u32 = 0x400;
    let mut head = [0u8; 52];
    let n = std::fs::File::open(image)
        .and_then(|mut f| {
            let mut n = 0;
            while n < head.len() {
                match f.read(&mut head[n..])? {
                    0 => break,
                    k => n += k,
                }
            }
            Ok(n)
        })
        .with_context(|| format!("cannot read the image {}", image.display()))?;
    let u16_at = |i: usize| u16::from_le_bytes([head[i], head[i + 1]]);
    let u32_at = |i: usize| u32::from_le_bytes([head[i], head[i + 1], head[i + 2], head[i + 3]]);
    let what = if n < head.len() || head[..4] != *b"\x7fELF" {
        Some("not an ELF file")
    } else if head[4] != 1 || head[5] != 1 {
        Some("not a 32-bit little-endian ELF")
    } else if u16_at(18) != EM_ARM {
        Some("not an ARM executable")
    } else if u16_at(16) != ET_EXEC {
        Some("not an executable (a library or object file)")
    } else if (u32_at(36) & EF_ARM_ABI_FLOAT_HARD != 0) != (target == Target::M4f) {
        Some(if target == Target::M4f {
            "built without the FPU (soft-float), not for this board"
        } else {
            "built for an FPU (hard-float), which this board lacks"
        })
    } else {
        None
    };
    match what {
        Some(why) => bail!(
            "{} is not a control-loop image for {} ({why}): build it with `{}`",
            image.display(),
            target.triple(),
            target.build_command()
        ),
        None => Ok(()),
    }
}

/// A pool of board links; each episode borrows one for its whole run.
#[derive(Debug)]
pub struct Boards {
    /// The board they emulate.
    pub target: Target,
    free: Mutex<Pool>,
    returned: Condvar,
}

#[derive(Debug)]
struct Pool {
    free: Vec<BoardLink>,
    alive: usize,
}

impl Boards {
    /// Starts `count` QEMU processes on `image`.
    pub fn start(target: Target, image: &Path, count: usize) -> Result<Self> {
        match Process::new("qemu-system-arm")
            .arg("--version")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
        {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => bail!(INSTALL_QEMU),
            Err(e) => bail!("cannot run qemu-system-arm: {e}"),
            Ok(_) => {}
        }
        if !image.exists() {
            bail!(
                "no control-loop image at {}: build it with `{}`",
                image.display(),
                target.build_command()
            );
        }
        check_image(target, image)?;
        let links = (0..count.max(1))
            .map(|_| BoardLink::start(target, image))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            target,
            free: Mutex::new(Pool {
                alive: links.len(),
                free: links,
            }),
            returned: Condvar::new(),
        })
    }

    /// Runs `f` with a link of its own; waits while every link is in use.
    /// A link whose run failed is dropped (its QEMU stopped), so the pool
    /// never hands out a board in an unknown state.
    pub fn with_link<T>(&self, f: impl FnOnce(&mut BoardLink) -> Result<T>) -> Result<T> {
        let poisoned = || anyhow!("board pool poisoned");
        let mut link = {
            let mut pool = self.free.lock().map_err(|_| poisoned())?;
            loop {
                if let Some(l) = pool.free.pop() {
                    break l;
                }
                if pool.alive == 0 {
                    bail!("every board of the pool has failed");
                }
                pool = self.returned.wait(pool).map_err(|_| poisoned())?;
            }
        };
        let result = f(&mut link);
        let mut pool = self.free.lock().map_err(|_| poisoned())?;
        if result.is_ok() {
            pool.free.push(link);
        } else {
            pool.alive -= 1;
        }
        self.returned.notify_all();
        result
    }

    /// Every link's counters.
    pub fn reports(&self) -> Result<Vec<LoopReport>> {
        let mut pool = self
            .free
            .lock()
            .map_err(|_| anyhow!("board pool poisoned"))?;
        pool.free.iter_mut().map(BoardLink::report).collect()
    }
}
