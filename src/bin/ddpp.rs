//! `ddpp`: the command-line face of the crate (see `ddpp --help`).

use std::io::Read;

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
    match ddpp::cli::main_with(&args, &read) {
        Ok(out) => println!("{out}"),
        Err(e) => {
            let msg = e.to_string();
            // One line naming the field; usage text (if any) follows on later lines.
            eprintln!("error: {msg}");
            std::process::exit(2);
        }
    }
}
