//! `cargo xtask eval`: one scenario, analysis beside simulation — the `uavcomp eval` code path
//! of the `uavcomp-cli` library (one definition of the flags, one validation).

pub use uavcomp_cli::eval::EvalArgs;

pub fn eval(a: &EvalArgs) {
    if let Err(e) = uavcomp_cli::eval::eval_and_print(a) {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
