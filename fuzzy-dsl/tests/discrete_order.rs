//! Discrete points out of increasing x are refused by every reader, at
//! the term (a fuzzed FIS once read such a term, which the FLL reader then
//! refused when the engine was written and read back).

use fuzzy_dsl::Format;

fn refused(format: Format, source: &str) {
    let checked = format.read(source);
    assert!(checked.engine.is_none(), "{format:?} accepted:\n{source}");
    let text = checked.diagnostics.render("x", source, false);
    assert!(
        text.contains("points must be in increasing order of x"),
        "{format:?}: {text}"
    );
}

#[test]
fn every_reader_refuses_discrete_points_out_of_order() {
    refused(
        Format::Fis,
        "[System]\nName='d'\nType='mamdani'\nAndMethod='min'\nOrMethod='max'\n\
         ImpMethod='min'\nAggMethod='max'\nDefuzzMethod='centroid'\n\n\
         [Input1]\nName='x'\nRange=[0 6]\nNumMFs=1\n\
         MF1='high':'discretemf',[1 0 2 0.2 4 0.8 3 1]\n\n\
         [Output1]\nName='y'\nRange=[0 1]\nNumMFs=1\nMF1='a':'trimf',[0 0.5 1]\n\n\
         [Rules]\n1, 1 (1) : 1\n",
    );
    refused(
        Format::Fll,
        "Engine: d\nInputVariable: x\n  range: 0 6\n  term: high Discrete 1 0 2 0.2 4 0.8 3 1\n",
    );
    refused(
        Format::Fz,
        "controller d {\n    input x in 0.0 ..= 6.0 { high = discrete(1.0, 0.0, 4.0, 0.8, 3.0, 1.0) }\n    \
         output y in 0.0 ..= 1.0 { a = tri(0.0, 0.5, 1.0) }\n    default y = nan;\n    defuzzifier y = centroid(100);\n    \
         implication = min;\n    aggregation y = max;\n    if x is high then y is a;\n}\n",
    );
}
