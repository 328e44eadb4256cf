//! The `bayesteer` command line.

fn main() {
    println!("bayesteer {}", env!("CARGO_PKG_VERSION"));
}
