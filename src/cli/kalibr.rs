//! `gyrolab kalibr`: Kalibr's imu.yaml from the session (refused for a moving log without `--allow-motion`).

use super::*;

#[derive(Args, Debug)]
pub struct KalibrArgs {
    #[command(flatten)]
    pub load: LoadArgs,
    /// write the YAML here (atomically) instead of to standard output
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// where N and K come from: slopes (IEEE 952 read-off, as allan_variance_ros) or fit
    #[arg(long, default_value_t = crate::core::noise::kalibr::KalibrFrom::default())]
    pub from: crate::core::noise::kalibr::KalibrFrom,
    /// the axis to take (x, y, z or a channel name); default: the largest value over the axes
    #[arg(long)]
    pub axis: Option<String>,
    /// the `rostopic` to write (default: the log's IMU topic, or /imu0 for non-ROS logs)
    #[arg(long)]
    pub rostopic: Option<String>,
    /// channels of a text log: a list of names (default: the columns whose names say gyro/acc)
    #[arg(long, conflicts_with = "column")]
    pub channels: Option<String>,
    /// the curve N and K come from: oadev (default), or mdev, hdev, ohdev, totdev, htotdev,
    /// theo1 or theoh with their own relations (ohdev: K free of a rate ramp; theoh: to 0.75
    /// of the record)
    #[arg(long)]
    pub terms_from: Option<String>,
    /// write the file even when the log seems to move (its numbers then describe the motion)
    #[arg(long)]
    pub allow_motion: bool,
    /// multiply every value by F ≥ 1 for what the static model leaves out (the factor and the
    /// measured values go in the file's comments)
    #[arg(long, value_name = "F", default_value_t = crate::core::noise::kalibr::Inflate::default())]
    pub inflate: crate::core::noise::kalibr::Inflate,
}

pub(crate) fn kalibr_cmd(k: &KalibrArgs, out: &mut dyn Write) -> Result<(), CliError> {
    k.load.file_only()?;
    let settings = SessionSettings {
        analysis: Settings {
            allan: AllanSettings {
                terms_from: match &k.terms_from {
                    Some(t) => defaults::parse_terms_from(t, &EstimatorList::default())
                        .map_err(CliError::from)?,
                    None => None,
                },
                ..AllanSettings::default()
            },
            ..Settings::default()
        },
        channels: Some(k.channels.clone().unwrap_or_else(|| "all".into())),
        kalibr: KalibrSettings {
            from: k.from,
            axis: k.axis.clone(),
            rostopic: k.rostopic.clone(),
            allow_motion: k.allow_motion,
            inflate: k.inflate,
        },
        ..SessionSettings::default()
    };
    let file = k.load.session(settings)?.kalibr(None, None)?;
    match &k.out {
        Some(p) => {
            atomic_write(p, |w| w.write_all(file.yaml.as_bytes())).map_err(CliError::from)?;
            writeln!(out, "wrote {}", p.display()).map_err(io)?;
        }
        None => out.write_all(file.yaml.as_bytes()).map_err(io)?,
    }
    Ok(())
}
