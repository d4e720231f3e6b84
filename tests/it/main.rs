//! ikchain's integration tests, one binary (as ripgrep and cargo do): linking once on two
//! cores instead of once per file. `util` holds what the modules share.

mod util;

mod all_solvers;
mod angle_goals;
mod app;
mod app_views;
mod bad_inputs;
mod bad_inputs_files;
mod bench_cli;
mod cli;
mod docs;
mod edges;
mod faults;
mod feasible_cli;
mod fuzz_corpus;
mod golden;
mod hostile;
mod iterations;
mod iterations_cli;
mod link;
mod methods;
mod obstacles;
mod play;
mod poles;
mod properties;
mod render_cli;
mod replay;
mod rest;
mod restarts;
mod skeleton;
mod skeleton_app;
mod skeleton_cli;
mod skeleton_reach;
mod skeleton_scripts;
mod slides;
mod softness;
mod solver;
mod stretch;
mod web;
mod window;
