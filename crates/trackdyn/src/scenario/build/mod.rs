//! Validation of a [`Scenario`] and assembly of the [`Model`].
//!
//! Coordinates are collected first (bodies, rotors, beams, track masses),
//! ports are resolved to maps over them, rigid contacts and ties eliminate
//! coordinates, and inertias and elements are assembled over the remaining
//! free coordinates. Every error carries the key path of the offending value
//! ([`InputError`]). One place per part: `names`, `wheels` (tracks under the
//! wheels, contacts, tractions), `constraints` (ties), `elements` (force laws
//! by kind), `eliminate` (full to free coordinates, rotor frames),
//! `matrices` (`M`, weights, modal blocks), `motion`, `roughness` (random
//! inputs and realisations); channels are built in [`crate::channels`].

mod constraints;
mod elements;
mod eliminate;
mod matrices;
mod motion;
mod names;
mod roughness;
mod wheels;

pub use elements::build_element;
pub use motion::motion_from_spec;
pub use roughness::{realise_roughness, run_in_ramp};

use crate::components::{self, PortTable};
use crate::model::*;
use crate::scenario::schema::*;
use crate::scenario::validate::{bad, check, non_negative, positive, InputError};
use crate::tracks;
use eliminate::Free;
use std::collections::BTreeSet;
use std::path::Path as FsPath;

/// A coordinate eliminated before assembly, over full coordinates: (full
/// index, name, map, wheel index; `usize::MAX` for a tie).
type EliminatedFull = (usize, String, PortMap, usize);

/// Validate the simulation table.
pub fn check_simulation(s: &SimulationSpec) -> Result<(), InputError> {
    check("simulation.t_start_s", s.t_start_s, true, "")?;
    check(
        "simulation.t_end_s",
        s.t_end_s,
        s.t_end_s > s.t_start_s,
        &format!("must be > simulation.t_start_s = {} s", s.t_start_s),
    )?;
    positive("simulation.output_step_s", s.output_step_s, "s")?;
    let n = (s.t_end_s - s.t_start_s) / s.output_step_s;
    if n > 5e7 {
        return bad(
            "simulation.output_step_s",
            format!("gives {n:.3e} output points; at most 5e7 are allowed"),
        );
    }
    check(
        "simulation.rtol",
        s.rtol,
        s.rtol > 0.0 && s.rtol < 1.0,
        "must be in (0, 1)",
    )?;
    positive("simulation.atol", s.atol, "")?;
    if let Some(h) = s.max_step_s {
        positive("simulation.max_step_s", h, "s")?;
    }
    crate::scenario::limits::check_step_budget(s)?;
    if s.max_steps == 0 {
        return bad("simulation.max_steps", "must be >= 1");
    }
    for (k, v) in &s.initial_velocities {
        check(&format!("simulation.initial_velocities.{k}"), *v, true, "")?;
    }
    Ok(())
}

/// Build the model.
pub fn build(sc: &Scenario, base_dir: &FsPath) -> Result<Model, InputError> {
    check_simulation(&sc.simulation)?;
    crate::scenario::limits::check_sizes(sc)?;
    let gravity = check(
        "settings.gravity_m_per_s2",
        sc.settings.gravity_m_per_s2,
        sc.settings.gravity_m_per_s2 >= 0.0,
        "must be >= 0 m/s^2",
    )?;
    let mut prefixes = names::check_names(sc)?;

    // ---- paths (profiles, tracks) -----------------------------------------
    let mut paths = Vec::new();
    for p in &sc.paths {
        paths.push(tracks::build_path(p, base_dir)?);
    }

    // ---- coordinates and ports -------------------------------------------
    let Collected {
        table,
        inertias_full,
        mut elements_full,
        track_ports,
    } = collect(sc, &mut prefixes)?;

    // ---- wheels: contacts and eliminations; ties; elements ----------------
    let (wheels, mut eliminated_full) =
        wheels::add_contacts(sc, &table, &track_ports, &mut elements_full)?;
    constraints::add_ties(&table, &sc.constraints, &mut eliminated_full)?;
    for spec in &sc.elements {
        elements_full.push(build_element(&table, spec)?);
    }

    // ---- elimination: full → free coordinates; rotor frames ---------------
    let Free {
        free_index,
        coordinates,
        elim_maps,
        eliminated,
        inertias,
        elements,
        n_internal,
    } = eliminate::eliminate(&table, &eliminated_full, inertias_full, elements_full)?;
    let elim_pairs = eliminate::pairs(&eliminated_full, &elim_maps);

    // ---- creep-force contacts ---------------------------------------------
    let tractions = wheels::tractions(
        sc,
        &table,
        &wheels,
        &eliminated,
        &inertias,
        &free_index,
        &elim_pairs,
    )?;

    // ---- matrices ----------------------------------------------------------
    let n = coordinates.len();
    if n == 0 {
        return bad(
            "bodies",
            "the model has no free coordinate: add a body or a rotor",
        );
    }
    crate::scenario::limits::check_coordinates(n)?;
    let mut m = matrices::from_inertias(&inertias, &coordinates, wheels.len(), gravity);
    matrices::add_beams(&mut m, &table, gravity, &free_index, &elim_pairs);
    matrices::check_mass(&m.mass, &coordinates)?;

    let motion = motion_from_spec(&sc.motion)?;
    crate::scenario::limits::check_motion(&sc.motion, &*motion, &sc.simulation)?;
    crate::scenario::limits::check_track_coverage(sc, &*motion, &sc.simulation)?;
    let coherence = roughness::coherence(&sc.random)?;
    let spectral_points = roughness::spectral_points(&sc.random)?;

    let mut model = Model {
        name: sc.scenario.name.clone(),
        coordinates,
        eliminated,
        inertias,
        elements,
        wheels,
        paths,
        motion,
        gravity,
        n_internal,
        mass: m.mass,
        gravity_force: m.gravity_force,
        input_inertia: m.input_inertia,
        frame_inertia: m.frame_inertia,
        tractions,
        matrix_stiffness: m.matrix_stiffness,
        matrix_damping: m.matrix_damping,
        flexible_weight: m.flexible_weight,
        channels: vec![],
        coherence,
        spectral_points,
        random_start: sc.random.start,
        start_heights: None,
        port_velocities: vec![],
    };
    // refused also when nothing is realised, rather than ignored
    non_negative("random.run_in_m", sc.random.run_in_m, "m")?;
    if sc.random.realise {
        roughness::realise_roughness(&mut model, sc, sc.random.stream)?;
    }
    model.channels =
        crate::channels::build_channels(&model, &table, &free_index, &elim_pairs, &sc.channels)?;
    crate::scenario::limits::check_output_memory(&sc.simulation, model.channels.len())?;
    crate::scenario::limits::check_spectral_memory(model.spectral_points, model.channels.len())?;
    crate::scenario::limits::check_assembled(&model)?;
    model.port_velocities = crate::scenario::initial::port_velocities(
        &model,
        &table,
        &free_index,
        &elim_pairs,
        &sc.simulation.initial_velocities,
    )?;
    Ok(model)
}

/// The full coordinates with their ports, inertias and track elements.
struct Collected {
    table: PortTable,
    inertias_full: Vec<Inertia>,
    elements_full: Vec<(Element, PortMap)>,
    track_ports: Vec<wheels::TrackPort>,
}

/// Collect the coordinates and ports of the bodies, rotors, beams, the
/// tracks under the wheels, gears, point masses and rotary inertias.
fn collect(sc: &Scenario, prefixes: &mut BTreeSet<String>) -> Result<Collected, InputError> {
    let mut table = PortTable::default();
    let mut inertias_full: Vec<Inertia> = Vec::new();
    for b in &sc.bodies {
        components::add_body(&mut table, &mut inertias_full, b)?;
    }
    for r in &sc.rotors {
        components::add_rotor(&mut table, &mut inertias_full, r)?;
    }
    for b in &sc.beams {
        names::claim(prefixes, &format!("beams.{}.name", b.name), &b.name)?;
        components::add_beam(&mut table, b)?;
    }
    // Track masses first (so wheels can refer to them), then wheels.
    let mut elements_full: Vec<(Element, PortMap)> = Vec::new();
    let track_ports =
        wheels::tracks_under_wheels(sc, &mut table, &mut inertias_full, &mut elements_full)?;
    components::add_gears(&mut table, &sc.gears)?;
    for pm in &sc.point_masses {
        components::add_point_mass(&table, &mut inertias_full, pm)?;
    }
    for ri in &sc.rotary_inertias {
        components::add_rotary_inertia(&table, &mut inertias_full, ri)?;
    }

    Ok(Collected {
        table,
        inertias_full,
        elements_full,
        track_ports,
    })
}
