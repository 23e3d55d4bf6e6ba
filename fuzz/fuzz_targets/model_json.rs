//! Model documents as arbitrary text: an error naming the problem, or a model whose
//! document round-trips and whose surfaces give finite values everywhere.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lipsurf_core::model::Model;
use lipsurf_fuzz::{check_model, check_params};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(model) = Model::from_json(text) else { return };
    let again = Model::from_json(&model.to_json()).expect("a loaded model's own document reads back");
    assert!(again == model, "the document does not round-trip");
    check_model(&model);
    check_params("silence", &[model.silence()]);
});
