//! Building the components of a model file: each instance's component is
//! found by name (in the file, in the files it includes, then in the
//! library), built once, and the model flattened.

use std::path::{Component as PathPart, Path, PathBuf};
use std::sync::Arc;

use rustc_hash::FxHashMap;

use super::{ModelFile, OverrideSpec, locate};
use crate::error::{Error, Result};
use crate::model::BondGraph;
use crate::model::compose::{Component, Override, library};

/// Builds and flattens the model of `file`, whose includes are relative to
/// `folder`.
pub(super) fn build(file: &ModelFile, folder: Option<&Path>) -> Result<BondGraph> {
    let scope = Scope::new(file, folder.map(Path::to_path_buf), None)?;
    let model = Builder::default().component(file, "model".to_string(), &scope)?;
    model.flatten()
}

/// The component of a file with no includes (a library file), built.
pub(super) fn component_of(spec: &ModelFile) -> Result<Arc<Component>> {
    let scope = Scope::new(spec, None, None)?;
    Builder::default().component(spec, format!("library {}", spec.name), &scope)
}

/// A file read for its component.
struct Included {
    /// The path as written, joined to the including file's folder.
    path: String,
    /// The file's own path, to know it again under another spelling.
    canonical: PathBuf,
    text: String,
    file: ModelFile,
}

/// The components visible from inside one definition: its own, the files it
/// includes, those of the definitions around it.
struct Scope<'a> {
    file: &'a ModelFile,
    included: Vec<Included>,
    folder: Option<PathBuf>,
    parent: Option<&'a Scope<'a>>,
}

/// Where a component was found.
enum Found<'s> {
    Inline(&'s ModelFile),
    File(&'s Included),
    Library(&'static ModelFile),
}

impl<'a> Scope<'a> {
    /// The scope of `file`'s definitions, reading the files it includes.
    fn new(
        file: &'a ModelFile,
        folder: Option<PathBuf>,
        parent: Option<&'a Scope<'a>>,
    ) -> Result<Self> {
        let included = file
            .include
            .iter()
            .map(|written| read(written, folder.as_deref()))
            .collect::<Result<_>>()?;
        Ok(Scope {
            file,
            included,
            folder,
            parent,
        })
    }

    fn find(&self, name: &str) -> Option<Found<'_>> {
        if let Some(c) = self.file.components.iter().find(|c| c.name == name) {
            return Some(Found::Inline(c));
        }
        if let Some(i) = self.included.iter().find(|i| i.file.name == name) {
            return Some(Found::File(i));
        }
        match self.parent {
            Some(parent) => parent.find(name),
            None => library::spec(name).map(Found::Library),
        }
    }
}

/// Reads an included file; its path must stay inside the including file's
/// folder.
fn read(written: &str, folder: Option<&Path>) -> Result<Included> {
    let refuse = |reason: &str| Error::ComponentFile {
        path: written.to_string(),
        reason: reason.to_string(),
    };
    let relative = Path::new(written);
    if relative.is_absolute() || relative.components().any(|p| p == PathPart::ParentDir) {
        return Err(refuse(
            "component files are given relative to the model's folder, inside it (no absolute path, no `..`)",
        ));
    }
    let Some(folder) = folder else {
        return Err(refuse(
            "the model was not read from a file, so there is no folder to find it in",
        ));
    };
    let path = folder.join(relative);
    let bytes = std::fs::read(&path).map_err(|e| refuse(&e.to_string()))?;
    let shown = path.display().to_string();
    let text = super::text_from_bytes(bytes).map_err(|e| Error::InFile {
        path: shown.clone(),
        error: Box::new(e),
    })?;
    let file = ModelFile::parse(&text).map_err(|e| Error::InFile {
        path: shown.clone(),
        error: Box::new(e),
    })?;
    Ok(Included {
        canonical: std::fs::canonicalize(&path).unwrap_or(path),
        path: shown,
        text,
        file,
    })
}

/// Components built so far, and the definitions being built (to catch one
/// that contains itself).
#[derive(Default)]
struct Builder {
    built: FxHashMap<String, Arc<Component>>,
    building: Vec<(String, String)>,
}

impl Builder {
    /// The component of definition `spec`, known as `key`, whose names are
    /// resolved in `scope` (the scope of its own definitions).
    fn component(
        &mut self,
        spec: &ModelFile,
        key: String,
        scope: &Scope,
    ) -> Result<Arc<Component>> {
        if let Some(done) = self.built.get(&key) {
            return Ok(Arc::clone(done));
        }
        if let Some(i) = self.building.iter().position(|(k, _)| *k == key) {
            let mut cycle: Vec<String> =
                self.building[i..].iter().map(|(_, n)| n.clone()).collect();
            cycle.push(spec.name.clone());
            return Err(Error::ComponentCycle { cycle });
        }
        self.building.push((key.clone(), spec.name.clone()));
        let mut connections = Vec::new();
        let body = spec.body(&mut |bond, name| {
            connections.push((bond.clone(), name));
            Ok(())
        })?;
        let mut c = Component::new(body);
        let mut parts: FxHashMap<&str, Arc<Component>> = FxHashMap::default();
        for inst in &spec.instances {
            let part = match parts.get(inst.component.as_str()) {
                Some(part) => Arc::clone(part),
                None => {
                    let Some(found) = scope.find(&inst.component) else {
                        return Err(Error::UnknownComponent {
                            name: inst.component.clone(),
                            library: library::names().map(str::to_string).collect(),
                        });
                    };
                    let part = self.part(found, scope).map_err(|e| Error::InInstance {
                        path: vec![inst.name.clone()],
                        component: inst.component.clone(),
                        error: Box::new(e),
                    })?;
                    parts.insert(&inst.component, Arc::clone(&part));
                    part
                }
            };
            let instance = c.instance(&inst.name, &part)?;
            for (name, value) in &inst.parameters {
                let value = match value {
                    OverrideSpec::Number(v) => Override::Value(*v),
                    OverrideSpec::Expr(e) => Override::Expr(e.clone()),
                };
                instance.set(name, value)?;
            }
            for (name, expr) in &inst.signals {
                instance.set(name, expr.as_str())?;
            }
        }
        for (bond, name) in connections {
            c.connection(Some(&name), &bond.from, &bond.to, bond.effort_by)?;
        }
        for port in &spec.ports {
            c.port(&port.name, &port.element, port.power)?;
        }
        self.building.pop();
        let c = Arc::new(c);
        self.built.insert(key, Arc::clone(&c));
        Ok(c)
    }

    /// The component `found` from `scope`, built.
    fn part(&mut self, found: Found, scope: &Scope) -> Result<Arc<Component>> {
        match found {
            Found::Inline(spec) => {
                let inner = Scope::new(spec, scope.folder.clone(), Some(scope))?;
                self.component(spec, format!("inline {spec:p}"), &inner)
            }
            Found::File(included) => {
                let folder = Path::new(&included.path).parent().map(Path::to_path_buf);
                let within = |e: Error| Error::InFile {
                    path: included.path.clone(),
                    error: Box::new(locate(&included.text, e)),
                };
                let inner = Scope::new(&included.file, folder, None).map_err(within)?;
                let key = format!("file {}", included.canonical.display());
                self.component(&included.file, key, &inner).map_err(within)
            }
            Found::Library(spec) => {
                let inner = Scope::new(spec, None, None)?;
                self.component(spec, format!("library {}", spec.name), &inner)
            }
        }
    }
}
