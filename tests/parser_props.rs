//! Property tests: no input, however mangled, panics the workflow front end.

use ejecta::workflow::load_bytes;
use proptest::prelude::*;

const VALID: &[&str] = &[include_str!("../workflows/quickstart.ej")];

fn fragments() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("{".to_string()),
        Just("}".to_string()),
        Just("(".to_string()),
        Just(")".to_string()),
        Just("[".to_string()),
        Just("\"".to_string()),
        Just(" km/s ".to_string()),
        Just(" / ".to_string()),
        Just(" ^ ".to_string()),
        Just("-".to_string()),
        Just(" 1e308 ".to_string()),
        Just(" nan ".to_string()),
        Just("\n".to_string()),
        Just(" body ".to_string()),
        Just(" material gas ".to_string()),
        "[a-z_]{1,8}",
        "[ -~]{1,6}",
        any::<String>(),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn mutated_workflows_never_panic(which in 0..VALID.len(), cut in 0usize..2000, len in 0usize..40, insert in fragments(), set in "[a-z_.]{0,24}=[ -~]{0,12}") {
        let base = VALID[which];
        let mut at = cut.min(base.len());
        while !base.is_char_boundary(at) { at -= 1; }
        let mut end = (at + len).min(base.len());
        while !base.is_char_boundary(end) { end -= 1; }
        let mutated = format!("{}{}{}", &base[..at], insert, &base[end..]);
        let _ = load_bytes("mutated.ej", mutated.as_bytes(), &[]);
        let _ = load_bytes("base.ej", base.as_bytes(), &[set]);
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let _ = load_bytes("bytes.ej", &bytes, &[]);
    }
}
