//! A progress bar on a terminal: the callback the library's runs report their fraction done
//! to (`milank::simulate::run_with_progress` and the other `*_with_progress` entry points).

use std::io::IsTerminal;

/// Steps of the bar.
const BAR_STEPS: u64 = 200;

/// A progress callback for a run of `years`: a bar on standard error when `show` is true and
/// standard error is a terminal; otherwise one that does nothing.
pub fn bar(show: bool, years: f64) -> Box<dyn FnMut(f64) + Send> {
    if !show || !std::io::stderr().is_terminal() {
        return Box::new(|_| {});
    }
    let bar = indicatif::ProgressBar::new(BAR_STEPS);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{spinner}} {{bar:40}} {{percent:>3}}% of {years:.3e} yr, ETA {{eta}}"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    Box::new(move |f: f64| {
        let pos = (BAR_STEPS as f64 * f).clamp(0.0, BAR_STEPS as f64) as u64;
        if pos > bar.position() {
            bar.set_position(pos);
        }
        if pos >= BAR_STEPS {
            bar.finish_and_clear();
        }
    })
}
