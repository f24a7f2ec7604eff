//! The graph of named solids, checked before anything is built and without recursion
//! (the file sets its depth): cycles, how deep names nest, and how many primitives
//! the scene expands to when every use of a name counts.
//!
//! The build then recurses at most [`Limits::nesting`] levels, and builds each named
//! solid once per inherited material (a DAG stays a DAG, see `build.rs`), so neither
//! its stack nor its memory can be run up by a short file: a chain of 10,000 names is
//! refused here, and so is `[solids.dN] union = ["dN-1", "dN-1"]` 30 levels deep (a
//! 1.3 KB file that expands to 2^30 spheres).

use crate::build::BuildError;
use crate::format::{LimitsDef, NodeDef, SceneFile};
use crate::text::{grouped, shown};
use serde_spanned::Spanned;
use std::collections::HashMap;

/// The limits a scene is checked against (`[limits]` in the file; `docs/limits.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Limits {
    /// How deep named solids may nest in one another.
    pub nesting: usize,
    /// How many primitives (shapes and meshes) the scene may expand to, a named solid
    /// counting once for every place that uses it.
    pub primitives: u64,
    /// How many vertices, and how many faces, a mesh file may hold.
    pub mesh_elements: usize,
}

/// The default of `[limits] nesting`.
pub(crate) const NESTING: i64 = 64;
/// The most `[limits] nesting` may say: the build recurses once per level, on a
/// thread whose stack is sized for it.
pub(crate) const MAX_NESTING: i64 = 1_000;
/// The default of `[limits] primitives`.
pub(crate) const PRIMITIVES: i64 = 1_000_000;
/// The most `[limits] primitives` may say.
pub(crate) const MAX_PRIMITIVES: i64 = 100_000_000;

/// The most `[limits] mesh-elements` may say.
pub(crate) const MAX_MESH_ELEMENTS: i64 = 1_000_000_000;

impl Limits {
    /// The file's limits, checked against their ranges.
    pub(crate) fn of(def: Option<&LimitsDef>) -> Result<Limits, BuildError> {
        let def = def.map_or_else(LimitsDef::default, Clone::clone);
        let nesting = crate::build::int_in(
            def.nesting.as_ref(),
            NESTING,
            1,
            MAX_NESTING,
            "[limits] nesting",
        )?;
        let primitives = crate::build::int_in(
            def.primitives.as_ref(),
            PRIMITIVES,
            1,
            MAX_PRIMITIVES,
            "[limits] primitives",
        )?;
        let mesh_elements = crate::build::int_in(
            def.mesh_elements.as_ref(),
            crate::MAX_ELEMENTS as i64,
            1,
            MAX_MESH_ELEMENTS,
            "[limits] mesh-elements",
        )?;
        Ok(Limits {
            nesting,
            primitives,
            mesh_elements,
        })
    }
}

/// The names a node refers to, in the order they appear.
pub(crate) fn references(node: &NodeDef) -> impl Iterator<Item = &Spanned<String>> {
    let lists = [
        &node.union,
        &node.intersection,
        &node.difference,
        &node.group,
    ];
    node.solid
        .iter()
        .chain(node.complement.iter())
        .chain(lists.into_iter().flatten().flat_map(|l| l.get_ref().iter()))
}

/// What is known of a named solid once its references are done.
#[derive(Clone, Copy)]
enum State {
    /// On the walk's path.
    Open,
    /// Done: its primitive count, its nesting height (1 for a solid that names none)
    /// and the depth of the tree it builds.
    Done {
        primitives: u64,
        height: usize,
        depth: usize,
    },
}

/// The deepest solid tree a scene may build: a ray's walk through set operations
/// recurses once per level (the render threads' stacks are sized for it, see
/// `rt-cli`). Not raisable; `[limits] nesting` at its ceiling with unions of 64
/// operands at every level builds 6,000 levels.
pub const MAX_TREE_DEPTH: usize = 10_000;

/// The levels a node adds to the tree above its references: its own node (a set
/// operation of `k` operands as a balanced tree of `ceil(log2 k)` levels, a
/// difference one more for its cut), a complement, and one for its transform.
fn own_levels(node: &NodeDef) -> usize {
    let log2 = |k: usize| k.max(1).next_power_of_two().trailing_zeros() as usize;
    let count = |l: &Option<Spanned<Vec<Spanned<String>>>>| l.as_ref().map(|l| l.get_ref().len());
    let set = if let Some(k) = count(&node.union).or(count(&node.intersection)) {
        log2(k)
    } else if let Some(k) = count(&node.difference) {
        1 + log2(k.saturating_sub(1))
    } else if node.group.is_some() || node.complement.is_some() {
        1
    } else if node.solid.is_some() {
        0
    } else {
        2 // a primitive or a mesh, perhaps placed at its centre
    };
    set + usize::from(!node.transform.is_empty() || !node.animate.is_empty())
}

/// Checks the graph of `file`'s named solids and objects against `limits`: no cycle,
/// no chain of names deeper than `limits.nesting`, and no more than
/// `limits.primitives` primitives in all; returns how many each object expands to.
/// Unknown names are left to the build, which suggests a known one.
pub(crate) fn check(file: &SceneFile, limits: Limits) -> Result<Vec<u64>, BuildError> {
    let index: HashMap<&str, (&Spanned<String>, &Spanned<NodeDef>)> = file
        .solids
        .iter()
        .map(|(name, def)| (name.get_ref().as_str(), (name, def)))
        .collect();
    let mut state: HashMap<&str, State> = HashMap::with_capacity(index.len());
    // Every named solid, in the order the build checks them, then the objects. A
    // cycle anywhere is reported before a limit (a cycle of 10,000 names is first of
    // all a cycle), so the walk goes on past the first limit exceeded.
    let mut exceeded = None;
    for name in file.solids.keys() {
        walk(name.get_ref(), &index, &mut state, limits, &mut exceeded)?;
    }
    if let Some(err) = exceeded {
        return Err(err);
    }
    let mut total = 0u64;
    let mut counts = Vec::with_capacity(file.objects.len());
    for object in &file.objects {
        // The walk above kept every chain of names within the nesting limit.
        let (primitives, _, depth) = sum(object.get_ref(), &state);
        if depth > MAX_TREE_DEPTH {
            return Err(too_deep_tree(object.span(), "this object", depth));
        }
        total = total.saturating_add(primitives);
        counts.push(primitives);
        if total > limits.primitives {
            return Err(too_many(
                object.span(),
                "the scene's objects",
                total,
                limits,
            ));
        }
    }
    Ok(counts)
}

/// The primitive count, the nesting height of its references and the tree depth of
/// a node whose references are all done.
fn sum(node: &NodeDef, state: &HashMap<&str, State>) -> (u64, usize, usize) {
    let own = own_levels(node);
    let mut refs = references(node).peekable();
    if refs.peek().is_none() {
        return (1, 0, own); // a primitive or a mesh
    }
    let (n, h, d) = refs.fold((0u64, 0, 0), |(n, h, d), name| {
        match state.get(name.get_ref().as_str()) {
            Some(State::Done {
                primitives,
                height,
                depth,
            }) => (n.saturating_add(*primitives), h.max(*height), d.max(*depth)),
            // Unknown (the build reports it) or still open (a cycle, reported first).
            _ => (n, h, d),
        }
    });
    (n, h, d + own)
}

/// The references of a named solid on the walk's path still to visit.
type Refs<'a> = Box<dyn Iterator<Item = &'a Spanned<String>> + 'a>;

/// The depth-first walk from named solid `root`, with an explicit stack.
fn walk<'a>(
    root: &'a str,
    index: &HashMap<&'a str, (&'a Spanned<String>, &'a Spanned<NodeDef>)>,
    state: &mut HashMap<&'a str, State>,
    limits: Limits,
    exceeded: &mut Option<BuildError>,
) -> Result<(), BuildError> {
    if state.contains_key(root) {
        return Ok(());
    }
    // The path: each named solid with its references still to visit.
    let mut path: Vec<(&'a str, Refs<'a>)> = Vec::new();
    let open = |name: &'a str, state: &mut HashMap<&'a str, State>| {
        state.insert(name, State::Open);
        let (_, def) = index[name];
        (
            name,
            Box::new(references(def.get_ref())) as Box<dyn Iterator<Item = _>>,
        )
    };
    path.push(open(root, state));
    while let Some((name, refs)) = path.last_mut() {
        let name = *name;
        match refs.next() {
            Some(reference) => {
                let key = reference.get_ref().as_str();
                match state.get(key) {
                    Some(State::Done { .. }) => {}
                    Some(State::Open) => {
                        let start = path.iter().position(|(n, _)| *n == key).unwrap_or(0);
                        let mut chain: Vec<&str> = path[start..].iter().map(|(n, _)| *n).collect();
                        chain.push(key);
                        return Err(BuildError::new(
                            reference.span(),
                            format!(
                                "solid `{}` contains itself: {}",
                                shown(key),
                                chain_text(&chain)
                            ),
                            "this reference closes the cycle",
                        ));
                    }
                    None if index.contains_key(key) => {
                        path.push(open(key, state));
                    }
                    None => {} // unknown: the build says so, with a suggestion
                }
            }
            None => {
                let (_, def) = index[name];
                let (primitives, height, depth) = sum(def.get_ref(), state);
                state.insert(
                    name,
                    State::Done {
                        primitives,
                        height: height + 1,
                        depth,
                    },
                );
                let (spanned, _) = index[name];
                if height >= limits.nesting && exceeded.is_none() {
                    *exceeded = Some(too_deep(spanned.span(), limits));
                }
                if depth > MAX_TREE_DEPTH && exceeded.is_none() {
                    let what = format!("solid `{}`", shown(name));
                    *exceeded = Some(too_deep_tree(spanned.span(), &what, depth));
                }
                if primitives > limits.primitives && exceeded.is_none() {
                    let what = format!("solid `{}`", shown(name));
                    *exceeded = Some(too_many(spanned.span(), &what, primitives, limits));
                }
                path.pop();
            }
        }
    }
    Ok(())
}

/// A chain of names for a message: all of a short one, the ends of a long one.
fn chain_text(chain: &[&str]) -> String {
    let show = |names: &[&str]| {
        names
            .iter()
            .map(|n| shown(n))
            .collect::<Vec<_>>()
            .join(" -> ")
    };
    if chain.len() <= 8 {
        show(chain)
    } else {
        format!(
            "{} -> ... ({} more) ... -> {}",
            show(&chain[..3]),
            chain.len() - 6,
            show(&chain[chain.len() - 3..])
        )
    }
}

fn too_deep(span: std::ops::Range<usize>, limits: Limits) -> BuildError {
    BuildError::new(
        span,
        format!(
            "named solids nest more than {} deep here (the limit `[limits] nesting`)",
            limits.nesting
        ),
        "this solid is one level too many",
    )
    .with_help(format!(
        "flatten the chain of names, or raise the limit: [limits] nesting = N, at most {}",
        grouped(MAX_NESTING as u64)
    ))
}

fn too_deep_tree(span: std::ops::Range<usize>, what: &str, depth: usize) -> BuildError {
    BuildError::new(
        span,
        format!(
            "{what} builds a tree {depth} levels deep, more than the {} a ray's walk may take",
            grouped(MAX_TREE_DEPTH as u64)
        ),
        "too deep once built",
    )
    .with_help(
        "each named solid adds its own levels (a set operation of k solids adds log2 k); \
         flatten the chain of names",
    )
}

fn too_many(span: std::ops::Range<usize>, what: &str, count: u64, limits: Limits) -> BuildError {
    BuildError::new(
        span,
        format!(
            "{what} expands to {} primitives, more than the limit of {} (`[limits] primitives`)",
            grouped(count),
            grouped(limits.primitives)
        ),
        "expands to too many primitives",
    )
    .with_help(format!(
        "every use of a named solid counts its primitives again; raise the limit with \
         [limits] primitives = N, at most {}",
        grouped(MAX_PRIMITIVES as u64)
    ))
}
