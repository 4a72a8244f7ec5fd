//! `sil-runner`: SIL orchestration.
fn main() {
    println!("sil-runner: not yet implemented");
}
