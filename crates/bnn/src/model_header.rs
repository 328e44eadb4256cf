//! One byte order for a model file's safetensors header.
//!
//! `safetensors::serialize` writes the `__metadata__` map in the iteration
//! order of the `HashMap` it is given, and every `HashMap` has its own
//! random order: the same model saved twice gave two different files.
//! [`canonical`] rewrites the header with its entries and the metadata's
//! keys sorted, so a model file is a function of the model alone (same
//! seed, same bytes). Readers do not care about the order: safetensors
//! locates each tensor by its `data_offsets`.

use std::collections::BTreeMap;

use serde_json::Value;

/// safetensors pads its header with spaces to a multiple of this.
const HEADER_ALIGN: usize = 8;

/// `bytes` (a whole safetensors file) with its header in canonical order.
pub(crate) fn canonical(bytes: &[u8]) -> Result<Vec<u8>, String> {
    let len: [u8; 8] = bytes
        .get(..8)
        .and_then(|b| b.try_into().ok())
        .ok_or("the file is shorter than its header length")?;
    let n = usize::try_from(u64::from_le_bytes(len)).map_err(|e| e.to_string())?;
    let end = 8usize.checked_add(n).ok_or("header length overflows")?;
    let header = bytes.get(8..end).ok_or("the header runs past the file")?;
    let mut entries: BTreeMap<String, Value> =
        serde_json::from_slice(header).map_err(|e| format!("header: {e}"))?;
    let mut text = String::from("{");
    if let Some(meta) = entries.remove("__metadata__") {
        let meta: BTreeMap<String, String> =
            serde_json::from_value(meta).map_err(|e| format!("__metadata__: {e}"))?;
        text.push_str("\"__metadata__\":");
        text.push_str(&serde_json::to_string(&meta).map_err(|e| e.to_string())?);
    }
    for (name, info) in &entries {
        if text.len() > 1 {
            text.push(',');
        }
        text.push_str(&serde_json::to_string(name).map_err(|e| e.to_string())?);
        text.push(':');
        text.push_str(&serde_json::to_string(info).map_err(|e| e.to_string())?);
    }
    text.push('}');
    while text.len() % HEADER_ALIGN != 0 {
        text.push(' ');
    }
    let mut out = Vec::with_capacity(8 + text.len() + bytes.len() - end);
    out.extend_from_slice(&(text.len() as u64).to_le_bytes());
    out.extend_from_slice(text.as_bytes());
    out.extend_from_slice(&bytes[end..]);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use safetensors::tensor::TensorView;
    use safetensors::{Dtype, SafeTensors};

    use super::*;

    fn file(meta: HashMap<String, String>) -> Vec<u8> {
        let a = [1f32, 2.0]
            .iter()
            .flat_map(|x| x.to_le_bytes())
            .collect::<Vec<u8>>();
        let b = [3f32]
            .iter()
            .flat_map(|x| x.to_le_bytes())
            .collect::<Vec<u8>>();
        let views = vec![
            (
                "b".to_string(),
                TensorView::new(Dtype::F32, vec![1], &b).unwrap(),
            ),
            (
                "a".to_string(),
                TensorView::new(Dtype::F32, vec![2], &a).unwrap(),
            ),
        ];
        safetensors::serialize(views, Some(meta)).unwrap()
    }

    fn meta() -> HashMap<String, String> {
        (0..16)
            .map(|i| (format!("key{i}"), format!("value {i}")))
            .collect()
    }

    #[test]
    fn maps_with_their_own_orders_give_one_file_that_reads_back_the_same() {
        let first = canonical(&file(meta())).unwrap();
        for _ in 0..8 {
            assert_eq!(canonical(&file(meta())).unwrap(), first);
        }
        assert_eq!(
            canonical(&first).unwrap(),
            first,
            "canonical twice is canonical once"
        );
        let st = SafeTensors::deserialize(&first).unwrap();
        assert_eq!(st.tensor("a").unwrap().data().len(), 8);
        assert_eq!(st.tensor("b").unwrap().data(), 3f32.to_le_bytes());
        let (_, m) = SafeTensors::read_metadata(&first).unwrap();
        assert_eq!(m.metadata().as_ref().unwrap(), &meta());
        assert_eq!(
            (8 + u64::from_le_bytes(first[..8].try_into().unwrap())) % 8,
            0
        );
    }

    #[test]
    fn a_cut_file_is_an_error_not_a_panic() {
        let f = file(meta());
        for cut in [0, 5, 8, 40] {
            assert!(canonical(&f[..cut]).is_err(), "cut at {cut}");
        }
    }
}
