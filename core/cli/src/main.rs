//! `lipsurf`: the command-line front end over lipsurf-core.
//!
//! Each subcommand lives in its own module and takes the arguments after its name.
//! Errors print one line on stderr and exit with status 1; usage errors exit with 2.

mod analyze_cmd;
mod args;
mod classify_cmd;
mod render_cmd;
mod train_cmd;

use std::process::ExitCode;

const USAGE: &str = "usage: lipsurf <command> [options]

commands:
  analyze IN.wav [--out FILE] [--fps 30] [--model M.json] [--closed 1.20-1.28,...]
          [--format json|csv|rhubarb-tsv|rhubarb-json|rhubarb-xml|dat] [--progress]
                                      pulses, segments, mouth values and frames
  render --pose jaw=1,flare=0.15,edges=0,corners=0 --out F.png [--size 256]
  render IN.wav|TIMELINE.json --out DIR [--size 256] [--fps 30] [--sheet [--columns N]]
                                      mouth pictures: one pose, PNG frames or a sprite sheet
  train --out MODEL.json aa=A.wav ee=E.wav ... [--adaptation none|shift-scale]
                                      a speaker model from labelled takes, with a report
  classify IN.wav [MORE.wav ...] [--model M] [--json]
                                      the nearest training sound per voiced segment
";

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let Some((command, rest)) = argv.split_first() else {
        eprint!("{USAGE}");
        return ExitCode::from(2);
    };
    let result = match command.as_str() {
        "-h" | "--help" | "help" => {
            print!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        "analyze" => analyze_cmd::run(rest),
        "render" => render_cmd::run(rest),
        "train" => train_cmd::run(rest),
        "classify" => classify_cmd::run(rest),
        other => Err(args::CliError::Usage(format!("unknown command '{other}'"))),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(args::CliError::Usage(m)) => {
            eprintln!("lipsurf: {m}\n\n{USAGE}");
            ExitCode::from(2)
        }
        Err(args::CliError::Failed(m)) => {
            eprintln!("lipsurf: {m}");
            ExitCode::from(1)
        }
    }
}
