//! `trackdyn matrices`: the linearised matrices as `.npy` files with a
//! JSON index.

use super::{load, result_set};
use crate::Source;
use anyhow::Result;
use serde_json::json;
use std::path::Path;

/// `trackdyn matrices`.
pub fn matrices(source: &Source, out: &Path) -> Result<()> {
    let loaded = load(source)?;
    let r = trackdyn::analysis::matrices::matrices(&loaded)?;
    crate::warnings::report(&loaded.file, &r.warnings)?;
    let (model, lin) = (&r.model, &r.linear);
    let (target, set) = (out, result_set(out)?);
    let out = set.dir();
    let arrays = r.exported();
    let mut index = serde_json::Map::new();
    for a in &arrays {
        let file = format!("{}.npy", a.name);
        let shape = if a.vector {
            trackdyn_io::npy::write_vector(&out.join(&file), a.values.as_slice())?;
            json!([a.values.nrows()])
        } else {
            let (r, c) = a.values.shape();
            trackdyn_io::npy::write_matrix(&out.join(&file), r, c, &a.row_major())?;
            json!([r, c])
        };
        index.insert(file, json!({ "shape": shape, "meaning": a.meaning }));
    }
    let v = json!({
        "trackdyn_version": env!("CARGO_PKG_VERSION"),
        "scenario": { "file": loaded.file, "sha256": loaded.hash() },
        "equations": trackdyn::analysis::matrices::EQUATIONS,
        "operating_point": { "speed_m_per_s": lin.op.v_ref, "acceleration_m_per_s2": lin.op.a_ref },
        "coordinates": model.coordinates.iter().map(|c| json!({"name": c.name, "unit": c.dof.unit(0)})).collect::<Vec<_>>(),
        "internal_states": model.elements.iter().filter(|e| e.state.is_some()).map(|e| e.name.clone()).collect::<Vec<_>>(),
        "inputs": model.wheels.iter().map(|w| json!({"wheel": w.name, "path": model.paths[w.path].name, "offset_m": w.offset_m, "unit": "m"})).collect::<Vec<_>>(),
        "channels": model.channels.iter().map(|c| json!({"name": c.name, "unit": c.unit})).collect::<Vec<_>>(),
        "files": index,
    });
    trackdyn_io::json::write_json_pretty(&out.join("index.json"), &v)?;
    set.commit()?;
    eprintln!(
        "wrote {} matrices, y0.npy, q0.npy and index.json to {}",
        arrays.len() - 2,
        target.display()
    );
    Ok(())
}
