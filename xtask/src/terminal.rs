//! The terminal face of the study library's events: tables on standard output, progress and
//! notices on standard error, a progress bar over the runs when standard error is a terminal
//! (plain lines with the remaining time otherwise, as in a CI log).

use dem_study::events::{line, Observer, ObserverHandle, StudyEvent};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;

/// Renders study events on the terminal.
#[derive(Default)]
pub struct Terminal {
    bar: Mutex<Option<ProgressBar>>,
}

impl Terminal {
    /// A handle for [`dem_study::StudyOptions::observer`].
    pub fn handle() -> ObserverHandle {
        ObserverHandle::new(Terminal::default())
    }
}

impl Observer for Terminal {
    fn event(&self, event: &StudyEvent) {
        let mut bar = self.bar.lock().unwrap_or_else(|e| e.into_inner());
        if let StudyEvent::RunsPlanned { total, .. } = event {
            bar.take().inspect(ProgressBar::finish_and_clear);
            if std::io::stderr().is_terminal() && *total > 0 {
                let b = ProgressBar::new(*total as u64);
                let style = "  {bar:40.cyan/blue} {pos}/{len} runs   elapsed {elapsed}   eta {eta}";
                ProgressStyle::with_template(style).into_iter().for_each(|s| b.set_style(s));
                *bar = Some(b);
            }
        }
        let text = line(event);
        match (event, bar.as_ref(), text) {
            (StudyEvent::Table(_), _, Some(t)) => println!("{t}"),
            (StudyEvent::RunFinished { done, total, .. }, Some(b), t) => {
                // The bar estimates the remaining time itself.
                t.inspect(|t| b.println(t.split("   eta").next().unwrap_or(t)));
                b.inc(1);
                if done >= total {
                    bar.take().inspect(ProgressBar::finish_and_clear);
                }
            }
            (_, Some(b), Some(t)) => b.println(t),
            (_, None, Some(t)) => eprintln!("{t}"),
            (_, _, None) => {}
        }
    }
}
