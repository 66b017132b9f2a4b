//! Teach robbie by showing it once, through the crate's API: load the paper's episodes, explain the training episode, learn a schema from it, plan figure 6 with it.

use robbie::{embedded, Budget, Doc, Robbie};

fn teach() -> Result<String, Box<dyn std::error::Error>> {
    let robbie = Robbie::in_memory()?;
    let docs = embedded::PAPER.iter().map(|(file, text)| Doc::parse(file, text)).collect::<Result<Vec<_>, _>>()?;
    robbie.load(&docs, false)?;
    let (training, world) = ("fig4", "fig6"); // the paper's figures 4 (the demonstration) and 6
    let lib = robbie.library(None)?;
    let ep = robbie.episode(training)?.ok_or("training episode not stored")?;
    let x = robbie.explain(&ep, &lib)?;
    let (_, learned, stored) = robbie.learn(&ep, &lib)?;
    let fig6 = robbie.episode(world)?.ok_or("world not stored")?;
    let goal = fig6.goal.clone().ok_or("the world has no goal")?;
    let plan = robbie.plan(&fig6, &goal, &robbie.library(None)?, Budget::default())?;
    let mut out = format!("{training}: goal {} reached, {} of {} commands needed\n", x.goal, x.needed.len(), x.commands.len());
    out += &format!("learned {} for {}\n", stored.name, learned.goal);
    out += &format!("plan for {goal} in {world}: {} commands, verified: {}\n", plan.commands.len(), plan.verified);
    for (i, c) in plan.commands.iter().enumerate() {
        out += &format!("  {}. {}  # {}\n", i + 1, c.text, c.reason);
    }
    if !(x.achieved && plan.verified) {
        return Err(format!("the lesson did not take:\n{out}").into());
    }
    Ok(out)
}

#[cfg_attr(test, allow(dead_code))]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    print!("{}", teach()?);
    Ok(())
}

#[test]
fn teaches_figure_six() {
    teach().unwrap();
}
