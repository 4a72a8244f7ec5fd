//! `sil-plant` command-line entry point.
fn main() {
    println!("sil-plant: subcommands are being implemented");
}
