//! Undo and redo of design changes. Designs are kept by modification *name*, so the history
//! survives a reload that reorders, adds or drops modifications.

#[derive(Default, Debug, Clone)]
pub struct History {
    undo: Vec<Vec<String>>,
    redo: Vec<Vec<String>>,
}

impl History {
    /// Record the design being left by a new change.
    pub fn record(&mut self, before: Vec<String>) {
        self.undo.push(before);
        self.redo.clear();
    }

    /// The design to go back to; `current` becomes redoable.
    pub fn undo(&mut self, current: Vec<String>) -> Option<Vec<String>> {
        let d = self.undo.pop()?;
        self.redo.push(current);
        Some(d)
    }

    pub fn redo(&mut self, current: Vec<String>) -> Option<Vec<String>> {
        let d = self.redo.pop()?;
        self.undo.push(current);
        Some(d)
    }

    pub fn depth(&self) -> (usize, usize) {
        (self.undo.len(), self.redo.len())
    }
}
