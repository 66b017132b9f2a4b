//! The facts files built into the binary: the domain knowledge and schema library that seed a new store, and the paper's example.

/// `facts/domain.robbie`: tolerances, gripper and table, loaded into every new store.
pub const DOMAIN: (&str, &str) = ("facts/domain.robbie", include_str!("../facts/domain.robbie"));

/// The built-in schema library: causality rules, task schemata, joint knowledge.
pub const SCHEMATA: [(&str, &str); 3] = [
    ("facts/schemata/causality.robbie", include_str!("../facts/schemata/causality.robbie")),
    ("facts/schemata/tasks.robbie", include_str!("../facts/schemata/tasks.robbie")),
    ("facts/schemata/joints.robbie", include_str!("../facts/schemata/joints.robbie")),
];

/// The paper's example: the training episode (figure 4) and the two planning worlds.
pub const PAPER: [(&str, &str); 3] = [
    ("facts/paper/fig4.robbie", include_str!("../facts/paper/fig4.robbie")),
    ("facts/paper/fig5.robbie", include_str!("../facts/paper/fig5.robbie")),
    ("facts/paper/fig6.robbie", include_str!("../facts/paper/fig6.robbie")),
];
