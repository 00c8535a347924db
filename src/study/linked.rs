//! Linked axes of a `[[grid]]` block: `linked = [["diameter", "piston_diameter"]]` takes
//! the named axes' lists element by element (the i-th diameter with the i-th piston
//! diameter) instead of crossing them; the group is then crossed with the block's other
//! axes. Every list of a group must have the same length.

use super::axis::{self, Axis, flatten};
use super::error::StudyError;
use super::registry::Registry;
use super::source::{KeyPath, SourceMap};

/// The block key that names the linked groups.
pub const KEY: &str = "linked";

/// The block without its `linked` key, and that key's value.
pub fn split(block: &toml::Table) -> (toml::Table, Option<toml::Value>) {
    let mut axes = block.clone();
    let linked = axes.remove(KEY);
    (axes, linked)
}

/// The block's dimensions: per group of linked axes (and per other axis, alone) the
/// positions in `axes` of its members, in the order the axes were written.
pub fn dimensions(
    source: &SourceMap,
    registry: &Registry,
    at: &KeyPath,
    linked: Option<&toml::Value>,
    axes: &[Axis],
) -> Result<Vec<Vec<usize>>, StudyError> {
    let key = at.clone().key(KEY);
    let valid = "a list of groups of this block's axes, e.g. linked = [[\"diameter\", \"piston_diameter\"]]";
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let Some(linked) = linked else {
        return Ok((0..axes.len()).map(|a| vec![a]).collect());
    };
    let Some(list) = linked.as_array() else {
        return Err(
            StudyError::at(source, &key, format!("{linked} is not a list of groups")).valid(valid),
        );
    };
    let names = |g: &[usize]| -> Vec<&str> {
        g.iter()
            .map(|&a| registry.param(axes[a].param).path)
            .collect()
    };
    for (g, group) in list.iter().enumerate() {
        let at_group = key.clone().index(g);
        let members = group.as_array().filter(|m| m.len() >= 2).ok_or_else(|| {
            StudyError::at(
                source,
                &at_group,
                format!("{group} is not a group of two or more axes"),
            )
            .valid(valid)
        })?;
        let mut positions = Vec::new();
        for (m, name) in members.iter().enumerate() {
            let at_member = at_group.clone().index(m);
            let param = name.as_str().and_then(|n| registry.find(n)).map(|(i, _)| i);
            let position = param.and_then(|p| axes.iter().position(|a| a.param == p));
            let Some(position) = position else {
                let all: Vec<&str> = axes.iter().map(|a| registry.param(a.param).path).collect();
                return Err(StudyError::at(
                    source,
                    &at_member,
                    format!("{name} is not an axis of this block"),
                )
                .valid(format!("one of its axes: {}", all.join(", "))));
            };
            if groups
                .iter()
                .chain([&positions])
                .any(|g| g.contains(&position))
            {
                return Err(
                    StudyError::at(source, &at_member, format!("{name} is linked twice"))
                        .valid("each axis in at most one group, once"),
                );
            }
            positions.push(position);
        }
        let lengths: Vec<usize> = positions.iter().map(|&a| axes[a].values.len()).collect();
        if lengths.iter().any(|&n| n != lengths[0]) {
            let each: Vec<String> = names(&positions)
                .iter()
                .zip(&lengths)
                .map(|(n, l)| format!("{n} has {l}"))
                .collect();
            return Err(StudyError::at(
                source,
                &at_group,
                format!("linked lists of unequal length: {}", each.join(", ")),
            )
            .valid("lists of one length, taken element by element"));
        }
        groups.push(positions);
    }
    let linked_axes: Vec<usize> = groups.iter().flatten().copied().collect();
    let mut dims: Vec<Vec<usize>> = Vec::new();
    for a in 0..axes.len() {
        if let Some(g) = groups.iter().find(|g| g[0] == a) {
            dims.push(g.clone());
        } else if !linked_axes.contains(&a) {
            dims.push(vec![a]);
        }
    }
    Ok(dims)
}

/// How many cases a block gives (for the cap, before anything is built): the product of
/// its axes' counts, a linked group counting once (its first list's length).
pub fn count(block: &toml::Table) -> u128 {
    let (axes, linked) = split(block);
    let counts: Vec<(String, u128)> = flatten(&axes, &KeyPath::default())
        .iter()
        .map(|(name, v, _)| (name.clone(), axis::count(v)))
        .collect();
    let mut skip: Vec<&str> = Vec::new();
    if let Some(groups) = linked.as_ref().and_then(|l| l.as_array()) {
        for group in groups.iter().filter_map(|g| g.as_array()) {
            skip.extend(group.iter().skip(1).filter_map(|n| n.as_str()));
        }
    }
    counts
        .iter()
        .filter(|(name, _)| !skip.contains(&name.as_str()))
        .map(|(_, n)| *n)
        .product()
}
