//! `ddpp`: the command-line face of the crate (see `ddpp --help`).

use std::io::{Read, Write};

fn read(path: &str) -> std::io::Result<String> {
    if path == "-" {
        let mut s = String::new();
        std::io::stdin().read_to_string(&mut s)?;
        Ok(s)
    } else {
        std::fs::read_to_string(path)
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut note = |m: &str| eprintln!("ddpp: {m}");
    let mut write = |path: &str, contents: &str| -> std::io::Result<()> {
        if let Some(dir) = std::path::Path::new(path).parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)?;
        }
        std::fs::write(path, contents)
    };
    match ddpp::cli::main_with_files(&args, &read, &mut note, &mut write) {
        Ok(out) => {
            // A reader that stops early (`ddpp run | head`) closes the pipe: that is not an
            // error of ours, and must not become a panic.
            let mut stdout = std::io::stdout().lock();
            if let Err(e) = writeln!(stdout, "{out}").and_then(|_| stdout.flush()) {
                if e.kind() != std::io::ErrorKind::BrokenPipe {
                    eprintln!("error: cannot write the output: {e}");
                    std::process::exit(2);
                }
            }
        }
        Err(e) => {
            let msg = e.to_string();
            // One line naming the field; usage text (if any) follows on later lines.
            eprintln!("error: {msg}");
            std::process::exit(2);
        }
    }
}
