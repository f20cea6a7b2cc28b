//! The order in which a Gauss-Seidel master steps the components, derived from the direct
//! feedthrough each model structure declares, and detection of algebraic loops.
use std::collections::HashMap;

use crate::model_description::Causality;
use crate::system::{System, VariableRef};
use crate::{Error, Result};

/// For each component, the inputs (0-based variable positions) that reach some output of
/// the same component directly.
fn feedthrough_inputs(system: &System) -> Vec<HashMap<usize, Vec<usize>>> {
    system
        .components
        .iter()
        .map(|c| {
            let md = &c.fmu.model_description;
            let mut map: HashMap<usize, Vec<usize>> = HashMap::new();
            for (position, v) in md.model_variables.iter().enumerate() {
                if v.causality != Causality::Output {
                    continue;
                }
                for input in md.output_input_dependencies(position) {
                    map.entry(input).or_default().push(position);
                }
            }
            map
        })
        .collect()
}

/// Finds a cycle through connections and direct feedthrough, as qualified variable names.
pub fn find_algebraic_loop(system: &System) -> Option<Vec<String>> {
    let feedthrough = feedthrough_inputs(system);
    // Variable graph: output -> connected input -> outputs it feeds through to.
    let mut edges: HashMap<VariableRef, Vec<VariableRef>> = HashMap::new();
    for c in &system.connections {
        edges.entry(c.from).or_default().push(c.to);
        if let Some(outputs) = feedthrough[c.to.component].get(&c.to.variable) {
            for &o in outputs {
                edges.entry(c.to).or_default().push(VariableRef {
                    component: c.to.component,
                    variable: o,
                });
            }
        }
    }
    let mut nodes: Vec<VariableRef> = edges.keys().copied().collect();
    nodes.sort();
    // Iterative depth-first search with colours: 0 new, 1 on the stack, 2 done.
    let mut colour: HashMap<VariableRef, u8> = HashMap::new();
    for &start in &nodes {
        if colour.get(&start).copied().unwrap_or(0) != 0 {
            continue;
        }
        let mut stack: Vec<(VariableRef, usize)> = vec![(start, 0)];
        colour.insert(start, 1);
        while let Some(&mut (node, ref mut next)) = stack.last_mut() {
            let successors = edges.get(&node).map(Vec::as_slice).unwrap_or(&[]);
            if *next < successors.len() {
                let s = successors[*next];
                *next += 1;
                match colour.get(&s).copied().unwrap_or(0) {
                    0 => {
                        colour.insert(s, 1);
                        stack.push((s, 0));
                    }
                    1 => {
                        let begin = stack.iter().position(|(n, _)| *n == s).unwrap_or(0);
                        return Some(
                            stack[begin..]
                                .iter()
                                .map(|(n, _)| system.qualified_name(*n))
                                .collect(),
                        );
                    }
                    _ => {}
                }
            } else {
                colour.insert(node, 2);
                stack.pop();
            }
        }
    }
    None
}

/// The Gauss-Seidel order: a component whose input feeds through to its outputs is stepped
/// after the component that drives that input, so its outputs at t_{n+1} use the newest
/// input. Ties keep declaration order. An algebraic loop is an error.
pub fn gauss_seidel_order(system: &System) -> Result<Vec<usize>> {
    if let Some(cycle) = find_algebraic_loop(system) {
        return Err(Error::AlgebraicLoop { cycle });
    }
    let n = system.components.len();
    let feedthrough = feedthrough_inputs(system);
    let mut before: Vec<Vec<usize>> = vec![Vec::new(); n];
    for c in &system.connections {
        if feedthrough[c.to.component].contains_key(&c.to.variable)
            && !before[c.to.component].contains(&c.from.component)
        {
            before[c.to.component].push(c.from.component);
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut placed = vec![false; n];
    while order.len() < n {
        let Some(next) = (0..n).find(|&k| !placed[k] && before[k].iter().all(|&p| placed[p]))
        else {
            // No variable-level loop, but each component on this cycle needs another's
            // newest outputs first: no sequential order is consistent.
            let rest: Vec<String> = (0..n)
                .filter(|&k| !placed[k])
                .map(|k| format!("{} (direct feedthrough)", system.components[k].name))
                .collect();
            return Err(Error::AlgebraicLoop { cycle: rest });
        };
        placed[next] = true;
        order.push(next);
    }
    Ok(order)
}
