//! Server counters and histograms, rendered as Prometheus text exposition
//! format (version 0.0.4) at `/metrics`.
//!
//! Everything is a relaxed atomic: cheap enough to bump on every frame. This
//! module only counts; it does not decide anything.

use std::fmt::Write;
use std::sync::atomic::{AtomicI64, AtomicU64, Ordering};
use std::time::Duration;

/// Upper bounds (seconds) of the latency histogram buckets.
const BUCKETS: [f64; 12] = [
    0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 5.0,
];

/// A cumulative histogram of durations.
#[derive(Debug, Default)]
pub struct Histogram {
    counts: [AtomicU64; BUCKETS.len()],
    count: AtomicU64,
    sum_ns: AtomicU64,
}

impl Histogram {
    pub fn observe(&self, d: Duration) {
        let s = d.as_secs_f64();
        if let Some(i) = BUCKETS.iter().position(|&b| s <= b) {
            self.counts[i].fetch_add(1, Ordering::Relaxed);
        }
        self.count.fetch_add(1, Ordering::Relaxed);
        self.sum_ns
            .fetch_add(d.as_nanos().min(u64::MAX as u128) as u64, Ordering::Relaxed);
    }

    pub fn count(&self) -> u64 {
        self.count.load(Ordering::Relaxed)
    }

    fn render(&self, out: &mut String, name: &str, help: &str) {
        let _ = writeln!(out, "# HELP {name} {help}\n# TYPE {name} histogram");
        let mut cumulative = 0;
        for (i, b) in BUCKETS.iter().enumerate() {
            cumulative += self.counts[i].load(Ordering::Relaxed);
            let _ = writeln!(out, "{name}_bucket{{le=\"{b}\"}} {cumulative}");
        }
        let count = self.count();
        let _ = writeln!(out, "{name}_bucket{{le=\"+Inf\"}} {count}");
        let sum = self.sum_ns.load(Ordering::Relaxed) as f64 / 1e9;
        let _ = writeln!(out, "{name}_sum {sum}\n{name}_count {count}");
    }
}

/// All server metrics.
#[derive(Debug, Default)]
pub struct Metrics {
    pub sessions: AtomicI64,
    pub rooms: AtomicI64,
    pub frames_in: AtomicU64,
    pub frames_stale: AtomicU64,
    pub inputs_skipped: AtomicU64,
    pub frames_out: AtomicU64,
    pub frames_dropped: AtomicU64,
    pub http_requests: AtomicU64,
    pub http_errors: AtomicU64,
    pub busy_rejections: AtomicU64,
    pub pose_seconds: Histogram,
    pub render_seconds: Histogram,
    pub encode_seconds: Histogram,
    pub build_seconds: Histogram,
}

impl Metrics {
    /// Prometheus text of every metric.
    pub fn render(&self) -> String {
        let mut out = String::new();
        let gauges = [
            (
                "mimic_stream_sessions",
                "Open /v1/stream connections.",
                self.sessions.load(Ordering::Relaxed),
            ),
            (
                "mimic_rooms",
                "Rooms in existence.",
                self.rooms.load(Ordering::Relaxed),
            ),
        ];
        for (name, help, v) in gauges {
            let _ = writeln!(out, "# HELP {name} {help}\n# TYPE {name} gauge\n{name} {v}");
        }
        let counters = [
            (
                "mimic_frames_in_total",
                "Sender frames accepted.",
                &self.frames_in,
            ),
            (
                "mimic_frames_stale_total",
                "Sender frames ignored as out of order.",
                &self.frames_stale,
            ),
            (
                "mimic_inputs_skipped_total",
                "Sender frames superseded before a room posed them (latest input wins).",
                &self.inputs_skipped,
            ),
            (
                "mimic_frames_out_total",
                "Frames written to receivers.",
                &self.frames_out,
            ),
            (
                "mimic_frames_dropped_total",
                "Frames skipped for slow receivers (latest frame wins).",
                &self.frames_dropped,
            ),
            (
                "mimic_http_requests_total",
                "HTTP requests served.",
                &self.http_requests,
            ),
            (
                "mimic_http_errors_total",
                "HTTP requests answered with an error status.",
                &self.http_errors,
            ),
            (
                "mimic_busy_rejections_total",
                "Requests refused with 503 because the worker pool was full.",
                &self.busy_rejections,
            ),
        ];
        for (name, help, v) in counters {
            let v = v.load(Ordering::Relaxed);
            let _ = writeln!(
                out,
                "# HELP {name} {help}\n# TYPE {name} counter\n{name} {v}"
            );
        }
        self.pose_seconds.render(
            &mut out,
            "mimic_pose_seconds",
            "Time to pose a face for one room frame.",
        );
        self.render_seconds.render(
            &mut out,
            "mimic_render_seconds",
            "Time to render and encode one image.",
        );
        self.encode_seconds.render(
            &mut out,
            "mimic_encode_seconds",
            "Time to run the photo encoder (POST /v1/encode).",
        );
        self.build_seconds.render(
            &mut out,
            "mimic_build_seconds",
            "Time to build a personalised model.",
        );
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_buckets_are_cumulative_in_prometheus_text() {
        let m = Metrics::default();
        m.render_seconds.observe(Duration::from_micros(300));
        m.render_seconds.observe(Duration::from_millis(20));
        m.frames_out.fetch_add(5, Ordering::Relaxed);
        m.inputs_skipped.fetch_add(3, Ordering::Relaxed);
        let text = m.render();
        assert!(text.contains("mimic_inputs_skipped_total 3\n"));
        assert!(text.contains("mimic_render_seconds_bucket{le=\"0.0005\"} 1\n"));
        assert!(text.contains("mimic_render_seconds_bucket{le=\"0.025\"} 2\n"));
        assert!(text.contains("mimic_render_seconds_bucket{le=\"+Inf\"} 2\n"));
        assert!(text.contains("mimic_render_seconds_count 2\n"));
        assert!(text.contains("mimic_frames_out_total 5\n"));
        for line in text.lines().filter(|l| !l.starts_with('#')) {
            let mut parts = line.split(' ');
            assert!(
                parts.next().is_some() && parts.next().is_some_and(|v| v.parse::<f64>().is_ok()),
                "{line}"
            );
        }
    }
}
