//! canopy's integration tests: one binary, one module tree.
//! - `sim`: the simulator's validation suite against analytic solutions;
//! - `scenario`: scenario files, the nominal Mars Smart Lander case and the CLI;
//! - `campaign`: dispersed campaigns: determinism, replay, failure recording;
//! - `report`: campaign statistics and the HTML/Markdown/JSON report;
//! - `sweep`: trade studies (`canopy sweep`) and the `--set` overrides their points are made of;
//! - `layout`: the code's structure (no import circle, no overlong file without a reason);
//! - `validation`: opening loads against flight (Mars 2020, ASPIRE SR02 and SR03).

mod campaign;
mod layout;
mod report;
mod scenario;
mod sim;
mod sweep;
mod validation;
