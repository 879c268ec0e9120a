//! A terminal taken over for a full-screen view (`agent human`'s player,
//! `recorder watch`), and given back.
//!
//! Not ratatui's own `init` / `restore`: they report a failure to restore
//! with `eprintln!`, and so does its `Terminal`'s drop when the cursor
//! cannot be shown again. `eprintln!` panics when stderr has gone, which is
//! exactly when a terminal is closed under a running view (a killed tmux
//! pane, a dropped ssh session); inside the panic hook ratatui installs,
//! that panic is a second one and aborts the process. Seen: a person's
//! agent killed by SIGABRT on its screen's thread before it could say
//! `Leave`, its slot recorded as lost. Here every step of giving the
//! terminal back ignores a terminal that is not there any more.

use ratatui::crossterm::execute;
use ratatui::crossterm::terminal::{disable_raw_mode, enable_raw_mode, EnterAlternateScreen, LeaveAlternateScreen};
use ratatui::prelude::CrosstermBackend;
use std::io::{self, stdout};
use std::ops::{Deref, DerefMut};
use std::sync::Once;

/// The terminal, in raw mode on its alternate screen until dropped.
#[derive(Debug)]
pub struct Screen {
    terminal: Option<ratatui::DefaultTerminal>,
}

impl Screen {
    /// Takes the terminal over. A panic from then on gives it back first
    /// (once per process, whatever the number of screens).
    pub fn take() -> io::Result<Screen> {
        static HOOK: Once = Once::new();
        HOOK.call_once(|| {
            let next = std::panic::take_hook();
            std::panic::set_hook(Box::new(move |info| {
                restore();
                next(info);
            }));
        });
        enable_raw_mode()?;
        if let Err(e) = execute!(stdout(), EnterAlternateScreen) {
            restore();
            return Err(e);
        }
        match ratatui::Terminal::new(CrosstermBackend::new(stdout())) {
            Ok(t) => Ok(Screen { terminal: Some(t) }),
            Err(e) => {
                restore();
                Err(e)
            }
        }
    }
}

impl Deref for Screen {
    type Target = ratatui::DefaultTerminal;
    fn deref(&self) -> &Self::Target {
        self.terminal.as_ref().unwrap_or_else(|| unreachable!("taken only in drop"))
    }
}

impl DerefMut for Screen {
    fn deref_mut(&mut self) -> &mut Self::Target {
        self.terminal.as_mut().unwrap_or_else(|| unreachable!("taken only in drop"))
    }
}

impl Drop for Screen {
    fn drop(&mut self) {
        if let Some(mut t) = self.terminal.take() {
            // Shown here, so that ratatui's drop has nothing to show (and
            // nothing to print when it cannot); a terminal that cannot show
            // it is gone, and its few buffers go with the process.
            if t.show_cursor().is_err() {
                std::mem::forget(t);
            }
        }
        restore();
    }
}

/// Gives the terminal back (raw mode off, the main screen again) if it is
/// still there; a closed one is left as it is. Safe from any thread, and
/// again after a [`Screen`] has gone (the player's agent calls it when its
/// screen's thread is stuck in a read of a closed terminal).
pub fn restore() {
    let _ = disable_raw_mode();
    let _ = execute!(stdout(), LeaveAlternateScreen);
}
