//! The suite's verdicts and its pass/fail table.

use serde::Serialize;

/// The verdict of one check.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub enum Verdict {
    Pass,
    /// What the controller did instead.
    Fail(String),
    /// Why the check did not run.
    Skipped(String),
}

/// One check's outcome.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct CheckOutcome {
    pub id: &'static str,
    pub what: &'static str,
    pub verdict: Verdict,
}

/// Every check's outcome, in the order they ran.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ConformanceReport {
    pub checks: Vec<CheckOutcome>,
}

impl ConformanceReport {
    /// Whether no check failed.
    pub fn passed(&self) -> bool {
        self.failures().next().is_none()
    }

    /// The checks that failed.
    pub fn failures(&self) -> impl Iterator<Item = &CheckOutcome> {
        self.checks
            .iter()
            .filter(|c| matches!(c.verdict, Verdict::Fail(_)))
    }

    /// The verdict of check `id`.
    pub fn verdict(&self, id: &str) -> Option<&Verdict> {
        self.checks.iter().find(|c| c.id == id).map(|c| &c.verdict)
    }

    /// The pass/fail table: one line per check, then the counts.
    pub fn table(&self) -> String {
        let w = self.checks.iter().map(|c| c.id.len()).max().unwrap_or(5);
        let mut out = format!("{:<w$}  result  check\n", "id");
        for c in &self.checks {
            let (tag, detail) = match &c.verdict {
                Verdict::Pass => ("pass", String::new()),
                Verdict::Fail(why) => ("FAIL", format!(": {why}")),
                Verdict::Skipped(why) => ("skip", format!(" ({why})")),
            };
            out += &format!("{:<w$}  {tag:<6}  {}{detail}\n", c.id, c.what);
        }
        let n = |f: fn(&Verdict) -> bool| self.checks.iter().filter(|c| f(&c.verdict)).count();
        out += &format!(
            "{} passed, {} failed, {} skipped\n",
            n(|v| *v == Verdict::Pass),
            n(|v| matches!(v, Verdict::Fail(_))),
            n(|v| matches!(v, Verdict::Skipped(_)))
        );
        out
    }
}
