//! How a command reads its log: `LoadArgs` (the file or `--sample`, columns, rate, units, topic) → load options and the session; `--units`.

use super::*;

/// How to read a log.
#[derive(Args, Debug, Clone)]
pub struct LoadArgs {
    /// the log: .csv, .txt, .csv.gz, .npy, a ROS 1 bag (.bag), MCAP (.mcap) or PX4 ULog (.ulg)
    #[arg(required_unless_present = "sample")]
    pub file: Option<PathBuf>,
    /// the bundled sample instead of a file: a static gyro, 2 h at 100 Hz with all five terms,
    /// made in memory by the simulator (the same samples as sample-data/static_100hz_2h.csv.gz)
    #[arg(long, conflicts_with_all = ["file", "column", "time_column", "rate", "units", "topic"])]
    pub sample: bool,
    /// data column: header name or 0-based index (default: first numeric non-time column)
    #[arg(long)]
    pub column: Option<String>,
    /// time column: name or index (default: a header cell called t, time, t_s, timestamp …)
    #[arg(long)]
    pub time_column: Option<String>,
    /// sample rate in Hz (required without a time column; overrides it otherwise)
    #[arg(long)]
    pub rate: Option<f64>,
    /// units of the data: one unit (deg/s, rad/s, deg/h; m/s^2, g, mg) or per group,
    /// "gyro=deg/s,accel=g". Text/.npy default deg/s and m/s²; ROS and PX4 logs are rad/s and
    /// m/s², and a unit given here converts them
    #[arg(long)]
    pub units: Option<UnitsArg>,
    /// IMU source of a ROS or PX4 log: topic (/imu/data) or PX4 topic/instance (sensor_gyro/1);
    /// default: the one with the most messages (list them with --channels list)
    #[arg(long)]
    pub topic: Option<String>,
    /// what the column holds: rate, angle (integrated) or increment (delta angle per sample)
    #[arg(long, default_value = "rate")]
    pub quantity: Quantity,
    /// ranges to leave out, START:END in seconds from the first sample, comma-separated
    /// (0:600,3600:3700); they behave as time gaps: no cluster spans one
    #[arg(long)]
    pub exclude: Option<Exclusions>,
    /// a file of ranges to leave out, one START:END a line (# starts a comment)
    #[arg(long, value_parser = exclude_file)]
    pub exclude_file: Option<Exclusions>,
    /// leave out the bias's warm-up at the log's start, where one is found (the adjacent-window
    /// test of `gyrolab dynamic`, windows of 1/64 of the log); a warning says what was left out
    #[arg(long)]
    pub exclude_warmup: bool,
}

/// `--exclude-file`: the file read and parsed as [`Exclusions`].
fn exclude_file(p: &str) -> Result<Exclusions, String> {
    let text = std::fs::read_to_string(p).map_err(|e| format!("{p}: {e}"))?;
    text.parse::<Exclusions>().map_err(|e| format!("{p}: {e}"))
}

impl LoadArgs {
    /// The file named, or the sample's name.
    pub fn path(&self) -> PathBuf {
        match &self.file {
            Some(f) if !self.sample => f.clone(),
            _ => PathBuf::from(sim::SAMPLE_NAME),
        }
    }

    /// The one series asked for: the file's, or the bundled sample made in memory.
    pub fn load(&self) -> Result<log::Series, CliError> {
        if self.exclude_warmup {
            return Ok(self.session(SessionSettings::default())?.series().clone());
        }
        match &self.file {
            Some(f) if !self.sample => log::load(f, &self.options()).map_err(CliError::from),
            _ => {
                let mut s = sample_series()?;
                s.exclude(&self.options().exclude)
                    .map_err(|e| CliError(format!("{}: {e}", sim::SAMPLE_NAME)))?;
                Ok(s)
            }
        }
    }

    /// The source named: the file, or the bundled sample.
    pub fn source(&self) -> Source {
        match &self.file {
            Some(f) if !self.sample => Source::File(f.clone()),
            _ => Source::Sample,
        }
    }

    /// A session on the source with `settings` (its load options these flags').
    pub fn session(&self, settings: SessionSettings) -> Result<Session, CliError> {
        Session::open(
            self.source(),
            SessionSettings {
                load: self.options(),
                exclude_warmup: self.exclude_warmup,
                ..settings
            },
            None,
        )
        .map_err(CliError::from)
    }

    /// Several channels of the file (the sample has one).
    /// With `--exclude-warmup`, the warm-up the loaded series shows is left out of every channel.
    pub fn load_channels(&self, sel: &ChannelSel) -> Result<Vec<log::Series>, CliError> {
        let f = self.file_only()?;
        let mut opts = self.options();
        if self.exclude_warmup {
            opts.exclude = self
                .session(SessionSettings::default())?
                .settings()
                .load
                .exclude
                .clone();
        }
        log::load_channels(f, &opts, sel).map_err(CliError::from)
    }

    pub(crate) fn file_only(&self) -> Result<&std::path::Path, CliError> {
        match &self.file {
            Some(f) if !self.sample => Ok(f),
            _ => Err(CliError(
                "the bundled sample is one gyro channel: --channels and kalibr need a log with several axes"
                    .into(),
            )),
        }
    }

    pub fn options(&self) -> LoadOptions {
        LoadOptions {
            column: self.column.as_deref().map(ColumnSel::parse),
            time_column: self.time_column.as_deref().map(ColumnSel::parse),
            rate_hz: self.rate,
            units: self.units.and_then(|u| u.gyro.or(u.single)),
            accel_units: self.units.and_then(|u| u.accel.or(u.single)),
            quantity: self.quantity,
            topic: self.topic.clone(),
            cancel: None,
            exclude: Exclusions(
                self.exclude
                    .iter()
                    .chain(&self.exclude_file)
                    .flat_map(|e| e.0.iter().copied())
                    .collect(),
            ),
        }
    }
}

/// The bundled sample as `load` would return it ([`session::sample_series`]).
pub fn sample_series() -> Result<log::Series, CliError> {
    session::sample_series().map_err(CliError::from)
}

/// `--units`: one unit, or "gyro=U,accel=U".
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct UnitsArg {
    pub single: Option<Unit>,
    pub gyro: Option<Unit>,
    pub accel: Option<Unit>,
}

impl std::str::FromStr for UnitsArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut u = UnitsArg::default();
        if !s.contains('=') {
            u.single = Some(s.parse()?);
            return Ok(u);
        }
        for part in s.split(',') {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| format!("'{part}': expected gyro=UNIT or accel=UNIT"))?;
            let unit: Unit = v.parse()?;
            let want = match k.trim() {
                "gyro" => Sensor::Gyro,
                "accel" | "acc" => Sensor::Accel,
                o => return Err(format!("unknown group '{o}': expected gyro or accel")),
            };
            if unit.sensor() != want {
                return Err(format!(
                    "{} is not a {} unit",
                    unit,
                    if want == Sensor::Gyro {
                        "gyro (deg/s, rad/s, deg/h)"
                    } else {
                        "accelerometer (m/s^2, g, mg)"
                    }
                ));
            }
            match want {
                Sensor::Gyro => u.gyro = Some(unit),
                Sensor::Accel => u.accel = Some(unit),
            }
        }
        Ok(u)
    }
}
