//! The component library: small components reached by name, from a model
//! file's instances (`component: "dc_motor"`) or from Rust
//! ([`component`]). Their files are in the crate's `library/` folder and
//! built into it; each starts with a comment that says what it models.
//!
//! | group | components (ports) |
//! |---|---|
//! | translational | `mass`, `spring`, `damper` (`p`, in), `force_source`, `fixed_wall`, `velocity_source` (`p`, out) |
//! | rotational | `inertia`, `torsion_spring`, `bearing_friction` (`p`, in), `gear` (`input` in, `output` out) |
//! | electrical | `resistor`, `capacitor`, `inductor` (`p`, in), `voltage_source`, `current_source`, `ground` (`p`, out) |
//! | machines | `dc_motor` (`terminals` in, `shaft` out) |
//! | formation | `robot`, `robot_frictionless` (`x`, `y` out), `virtual_link` (`follower_x`, `follower_y`, `partner_x`, `partner_y`, in), `virtual_link_unidirectional` (`follower_x`, `follower_y`, in) |
//!
//! A one-element component names its element after itself: instance `m1`
//! of `mass` has the element `m1_mass` and the state `p_m1_mass`.

use std::sync::{Arc, OnceLock};

use super::Component;
use crate::error::Result;
use crate::model::file::ModelFile;

/// The library's files, by component name.
const FILES: &[(&str, &str)] = &[
    (
        "bearing_friction",
        include_str!("../../../library/bearing_friction.ron"),
    ),
    ("capacitor", include_str!("../../../library/capacitor.ron")),
    (
        "current_source",
        include_str!("../../../library/current_source.ron"),
    ),
    ("damper", include_str!("../../../library/damper.ron")),
    ("dc_motor", include_str!("../../../library/dc_motor.ron")),
    (
        "fixed_wall",
        include_str!("../../../library/fixed_wall.ron"),
    ),
    (
        "force_source",
        include_str!("../../../library/force_source.ron"),
    ),
    ("gear", include_str!("../../../library/gear.ron")),
    ("ground", include_str!("../../../library/ground.ron")),
    ("inductor", include_str!("../../../library/inductor.ron")),
    ("inertia", include_str!("../../../library/inertia.ron")),
    ("mass", include_str!("../../../library/mass.ron")),
    ("resistor", include_str!("../../../library/resistor.ron")),
    ("robot", include_str!("../../../library/robot.ron")),
    (
        "robot_frictionless",
        include_str!("../../../library/robot_frictionless.ron"),
    ),
    ("spring", include_str!("../../../library/spring.ron")),
    (
        "torsion_spring",
        include_str!("../../../library/torsion_spring.ron"),
    ),
    (
        "virtual_link",
        include_str!("../../../library/virtual_link.ron"),
    ),
    (
        "virtual_link_unidirectional",
        include_str!("../../../library/virtual_link_unidirectional.ron"),
    ),
    (
        "velocity_source",
        include_str!("../../../library/velocity_source.ron"),
    ),
    (
        "voltage_source",
        include_str!("../../../library/voltage_source.ron"),
    ),
];

/// The library's files, read once.
fn specs() -> &'static [ModelFile] {
    static SPECS: OnceLock<Vec<ModelFile>> = OnceLock::new();
    SPECS.get_or_init(|| {
        FILES
            .iter()
            .map(|(name, text)| {
                // Shipped files are read by a test; failing here is a bug of ours.
                ModelFile::parse(text).unwrap_or_else(|e| panic!("library/{name}.ron: {e}"))
            })
            .collect()
    })
}

/// The names of the library's components, in alphabetical order.
pub fn names() -> impl Iterator<Item = &'static str> {
    FILES.iter().map(|(name, _)| *name)
}

/// The file of a library component.
pub fn spec(name: &str) -> Option<&'static ModelFile> {
    specs().iter().find(|s| s.name == name)
}

/// The text of a library component's file.
pub fn text(name: &str) -> Option<&'static str> {
    FILES.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// A library component, to instantiate from Rust.
///
/// ```
/// use bondgraph::model::compose::{library, Component};
/// use bondgraph::prelude::*;
///
/// let resistor = library::component("resistor").unwrap()?;
/// let mut model = Component::new(BondGraph::new("one resistor"));
/// model.body_mut().add("supply", ElementKind::se("1"))?;
/// model.instance("r1", &resistor)?.set("R", 2.0)?;
/// model.connect("supply", "r1.p")?;
/// let g = model.flatten()?;
/// assert!(g.element_id("r1_resistor").is_ok());
/// assert_eq!(g.parameters(), &[("r1_R".to_string(), 2.0)]);
/// # Ok::<(), bondgraph::Error>(())
/// ```
///
/// `None` for a name the library does not have.
pub fn component(name: &str) -> Option<Result<Arc<Component>>> {
    spec(name).map(crate::model::file::component_of)
}
