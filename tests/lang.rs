//! The facts language: printing then parsing gives back the same tree; errors name line and column.

use proptest::prelude::*;
use robbie::lang::ast::*;
use robbie::lang::{parse, print};

fn ident() -> impl Strategy<Value = String> {
    "[A-Za-z_][A-Za-z0-9_]{0,6}".prop_filter("not a keyword", |s| s != "not")
}

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        (-1000i32..1000).prop_map(|i| i as f64),
        (-1.0e6f64..1.0e6f64),
        Just(0.5),
        Just(1e-7),
        Just(-2.5e12),
    ]
}

fn term() -> impl Strategy<Value = Term> {
    let leaf = prop_oneof![
        number().prop_map(Term::num),
        ident().prop_map(Term::sym),
        "[a-z]{0,5}[\"\\\\ ]?[a-z]{0,3}".prop_map(|s| Term::Str(s, Span::default())),
        ident().prop_map(|v| Term::Var(v, Span::default())),
    ];
    leaf.prop_recursive(3, 24, 4, |inner| {
        prop_oneof![
            (ident(), prop::collection::vec(inner.clone(), 1..4)).prop_map(|(f, a)| Term::Compound(f, a, Span::default())),
            prop::collection::vec(inner.clone(), 0..4).prop_map(Term::list),
            (inner.clone(), inner, prop_oneof![Just(ArithOp::Add), Just(ArithOp::Sub), Just(ArithOp::Mul), Just(ArithOp::Div)])
                .prop_map(|(l, r, op)| Term::Arith(op, Box::new(l), Box::new(r), Span::default())),
        ]
    })
}

fn atom() -> impl Strategy<Value = Atom> {
    (ident(), prop::collection::vec(term(), 0..4)).prop_map(|(p, a)| Atom::new(p, a))
}

fn literal() -> impl Strategy<Value = Literal> {
    prop_oneof![
        atom().prop_map(Literal::Pos),
        atom().prop_map(Literal::Neg),
        (term(), term(), prop_oneof![Just(CmpOp::Lt), Just(CmpOp::Le), Just(CmpOp::Gt), Just(CmpOp::Ge), Just(CmpOp::Eq), Just(CmpOp::Ne)])
            .prop_map(|(left, right, op)| Literal::Cmp { op, left, right, span: Span::default() }),
    ]
}

fn clause() -> impl Strategy<Value = Clause> {
    prop_oneof![
        atom().prop_map(Clause::fact),
        (atom(), prop::collection::vec(literal(), 1..4)).prop_map(|(head, body)| Clause { kind: ClauseKind::Rule, head, body, span: Span::default() }),
        (atom(), prop::collection::vec(literal(), 1..3)).prop_map(|(head, body)| Clause { kind: ClauseKind::Definition, head, body, span: Span::default() }),
    ]
}

fn item() -> impl Strategy<Value = Item> {
    let flat = prop_oneof![
        clause().prop_map(Item::Clause),
        prop::collection::vec(literal(), 1..3).prop_map(|body| Item::Query(Query { body, span: Span::default() })),
    ];
    prop_oneof![
        3 => flat.clone(),
        1 => (ident(), ident(), prop::collection::vec(flat, 0..4))
            .prop_map(|(kind, name, items)| Item::Block(Block { kind, name, items, span: Span::default() })),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn parse_of_print_is_identity(items in prop::collection::vec(item(), 0..6)) {
        let m = Module { items };
        let text = print(&m);
        let back = parse(&text, "printed.robbie");
        prop_assert!(back.is_ok(), "printed text does not parse: {:?}\n{}", back.err(), text);
        prop_assert_eq!(back.unwrap(), m);
    }
}

/// Parse `src` and expect an error whose message is `expected` (with file:line:col).
fn check_error(src: &str, expected: &str) {
    let err = parse(src, "t.robbie").expect_err("this text must not parse");
    assert_eq!(err.to_string(), expected);
}

#[test]
fn syntax_errors_name_line_column_and_what_was_expected() {
    check_error("p(a, b)", "t.robbie:1:8: expected `.` to end the fact, or `:-` / `:=` to start a body, found end of file");
    check_error("p(a,\n  ).", "t.robbie:2:3: expected a term (a number, name, variable, string, list or `f(...)`), found `)`");
    check_error("p(1x).", "t.robbie:1:3: expected a number or a name (names start with a letter or `_`), found `1x`");
    check_error("p(\"abc).", "t.robbie:1:3: expected a closing `\"` on the same line, found an unterminated string");
    check_error("h :- p(?x) ?y.", "t.robbie:1:12: expected `,` or `.` after a body literal, found variable `?y`");
    check_error("episode e { p(1).", "t.robbie:1:18: expected `}` to close the episode block `e`, found end of file");
    check_error("p(? x).", "t.robbie:1:3: expected a variable name after `?` (as in `?piece`), found `?`");
    check_error("p(a) ; q.", "t.robbie:1:6: expected a name, number, variable, string or punctuation, found character ';'");
}

#[test]
fn numbers_rules_and_blocks_parse_as_written() {
    let m = parse("# comment\np(-1.5, 2e3, [x, \"s\"]).\nh(?x) :- p(?x, ?y), not q(?y), ?y >= 2, ?z = ?y * (1 + 2).\nepisode e {\n  goal(G(A)).\n}\n?- h(?x).", "t.robbie").unwrap();
    assert_eq!(
        print(&m),
        "p(-1.5, 2000, [x, \"s\"]).\nh(?x) :- p(?x, ?y), not q(?y), ?y >= 2, ?z = ?y * (1 + 2).\nepisode e {\n    goal(G(A)).\n}\n?- h(?x).\n"
    );
}

#[test]
fn a_long_chain_within_the_limit_prints_and_reads_back_the_same() {
    // 150 operators: the tree is 151 deep; printed with parentheses it must read back alike
    let src = format!("p({}).\n", vec!["1"; 151].join(" - "));
    let m = parse(&src, "chain.robbie").expect("within the limit");
    let printed = print(&m);
    assert_eq!(parse(&printed, "printed.robbie").expect("the printed form reads back"), m);
    // one level more than the limit is refused, however it is written
    let deep = format!("p({}).\n", vec!["1"; 201].join(" - "));
    assert!(parse(&deep, "deep.robbie").unwrap_err().message.contains("nested at most 200 deep"));
}

#[test]
fn errors_far_along_a_long_line_render_without_panicking() {
    for col in [10usize, 65_536, 65_537, 200_000] {
        let src = format!("{}q(.\n", " ".repeat(col));
        let e = parse(&src, "long.robbie").unwrap_err();
        assert!(e.to_string().contains(&format!("long.robbie:1:{}:", col + 3)), "{e}");
        let shown = format!("{:?}", miette::Report::new(e));
        assert!(shown.contains("q(."), "{shown}");
        assert!(shown.len() < 2_000, "the shown line is cut: {} bytes", shown.len());
        // the box's header names the file's column too, not the cut window's
        assert!(shown.contains(&format!("[long.robbie:1:{}]", col + 3)), "{shown}");
    }
}
