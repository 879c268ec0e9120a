//! A tidy table built row by row: named, nullable columns whose type is
//! set by the values they receive (integers widen to floats; anything
//! else mixed becomes text), so rows of different worlds and kinds — other
//! measures, other telemetry — share one table with nulls where a row has
//! no value.

use std::collections::HashMap;

/// One cell.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Int(i64),
    Float(f64),
    Bool(bool),
    Text(String),
    Null,
}

impl From<i64> for Value {
    fn from(v: i64) -> Self {
        Value::Int(v)
    }
}

impl From<u64> for Value {
    fn from(v: u64) -> Self {
        i64::try_from(v).map_or(Value::Float(v as f64), Value::Int)
    }
}

impl From<u32> for Value {
    fn from(v: u32) -> Self {
        Value::Int(i64::from(v))
    }
}

impl From<u8> for Value {
    fn from(v: u8) -> Self {
        Value::Int(i64::from(v))
    }
}

impl From<f32> for Value {
    fn from(v: f32) -> Self {
        Value::Float(f64::from(v))
    }
}

impl From<f64> for Value {
    fn from(v: f64) -> Self {
        Value::Float(v)
    }
}

impl From<bool> for Value {
    fn from(v: bool) -> Self {
        Value::Bool(v)
    }
}

impl From<String> for Value {
    fn from(v: String) -> Self {
        Value::Text(v)
    }
}

impl From<&str> for Value {
    fn from(v: &str) -> Self {
        Value::Text(v.to_string())
    }
}

impl<T: Into<Value>> From<Option<T>> for Value {
    fn from(v: Option<T>) -> Self {
        v.map_or(Value::Null, Into::into)
    }
}

impl Value {
    /// A JSON value as a cell: arrays and objects as their JSON text.
    pub fn from_json(v: &serde_json::Value) -> Value {
        match v {
            serde_json::Value::Null => Value::Null,
            serde_json::Value::Bool(b) => Value::Bool(*b),
            serde_json::Value::Number(n) => {
                n.as_i64().map_or_else(|| Value::Float(n.as_f64().unwrap_or(f64::NAN)), Value::Int)
            }
            serde_json::Value::String(s) => Value::Text(s.clone()),
            other => Value::Text(other.to_string()),
        }
    }

    fn text(&self) -> Option<String> {
        match self {
            Value::Int(v) => Some(v.to_string()),
            Value::Float(v) => Some(v.to_string()),
            Value::Bool(v) => Some(v.to_string()),
            Value::Text(v) => Some(v.clone()),
            Value::Null => None,
        }
    }
}

/// One column's cells.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// No value yet (every cell null): written as text.
    Empty(usize),
    Int(Vec<Option<i64>>),
    Float(Vec<Option<f64>>),
    Bool(Vec<Option<bool>>),
    Text(Vec<Option<String>>),
}

impl Column {
    pub fn len(&self) -> usize {
        match self {
            Column::Empty(n) => *n,
            Column::Int(v) => v.len(),
            Column::Float(v) => v.len(),
            Column::Bool(v) => v.len(),
            Column::Text(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn push_null(&mut self) {
        match self {
            Column::Empty(n) => *n += 1,
            Column::Int(v) => v.push(None),
            Column::Float(v) => v.push(None),
            Column::Bool(v) => v.push(None),
            Column::Text(v) => v.push(None),
        }
    }

    /// The cell at `row` as text (`None`: null), for CSV.
    pub fn text(&self, row: usize) -> Option<String> {
        match self {
            Column::Empty(_) => None,
            Column::Int(v) => v[row].map(|x| x.to_string()),
            Column::Float(v) => v[row].map(|x| x.to_string()),
            Column::Bool(v) => v[row].map(|x| x.to_string()),
            Column::Text(v) => v[row].clone(),
        }
    }

    fn to_text(&self) -> Vec<Option<String>> {
        (0..self.len()).map(|r| self.text(r)).collect()
    }

    /// Sets the last cell (a null pushed for this row) to `v`, widening the
    /// column's type when `v` does not fit it.
    fn set_last(&mut self, v: Value) {
        let last = self.len() - 1;
        match (&mut *self, v) {
            (_, Value::Null) => {}
            (Column::Int(c), Value::Int(x)) => c[last] = Some(x),
            (Column::Float(c), Value::Float(x)) => c[last] = Some(x),
            (Column::Float(c), Value::Int(x)) => c[last] = Some(x as f64),
            (Column::Bool(c), Value::Bool(x)) => c[last] = Some(x),
            (Column::Text(c), v) => c[last] = v.text(),
            (Column::Empty(n), v) => {
                let n = *n;
                *self = match v {
                    Value::Int(x) => Column::Int(nulls_then(n, x)),
                    Value::Float(x) => Column::Float(nulls_then(n, x)),
                    Value::Bool(x) => Column::Bool(nulls_then(n, x)),
                    Value::Text(x) => Column::Text(nulls_then(n, x)),
                    Value::Null => Column::Empty(n),
                };
            }
            (Column::Int(c), Value::Float(x)) => {
                let mut f: Vec<Option<f64>> = c.iter().map(|v| v.map(|i| i as f64)).collect();
                f[last] = Some(x);
                *self = Column::Float(f);
            }
            (col, v) => {
                let mut t = col.to_text();
                t[last] = v.text();
                *self = Column::Text(t);
            }
        }
    }
}

fn nulls_then<T>(n: usize, last: T) -> Vec<Option<T>> {
    let mut v: Vec<Option<T>> = (1..n).map(|_| None).collect();
    v.push(Some(last));
    v
}

/// Columns in the order they first appeared, all of one length.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    names: Vec<String>,
    index: HashMap<String, usize>,
    columns: Vec<Column>,
    rows: usize,
}

impl Table {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Every column, named, in order.
    pub fn columns(&self) -> impl Iterator<Item = (&str, &Column)> {
        self.names.iter().map(String::as_str).zip(&self.columns)
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.index.get(name).map(|&i| &self.columns[i])
    }

    /// Adds a row: the given cells, and nulls in every other column (a new
    /// column starts with nulls in the rows before).
    pub fn push<'a>(&mut self, cells: impl IntoIterator<Item = (&'a str, Value)>) {
        for c in &mut self.columns {
            c.push_null();
        }
        self.rows += 1;
        for (name, v) in cells {
            let i = match self.index.get(name) {
                Some(&i) => i,
                None => {
                    self.names.push(name.to_string());
                    self.columns.push(Column::Empty(self.rows));
                    self.index.insert(name.to_string(), self.columns.len() - 1);
                    self.columns.len() - 1
                }
            };
            self.columns[i].set_last(v);
        }
    }

    /// Appends every row of `other` (columns joined by name).
    pub fn append(&mut self, other: &Table) {
        for r in 0..other.rows {
            let cells: Vec<(&str, Value)> = other
                .columns()
                .map(|(n, c)| {
                    let v = match c {
                        Column::Empty(_) => Value::Null,
                        Column::Int(v) => v[r].into(),
                        Column::Float(v) => v[r].into(),
                        Column::Bool(v) => v[r].into(),
                        Column::Text(v) => v[r].clone().into(),
                    };
                    (n, v)
                })
                .collect();
            self.push(cells);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_take_the_type_of_their_values_and_widen_when_mixed() {
        let mut t = Table::new();
        t.push([("a", Value::Int(1)), ("b", Value::Text("x".into()))]);
        t.push([("a", Value::Float(2.5)), ("c", Value::Bool(true))]);
        t.push([("a", Value::Int(3)), ("b", Value::Int(7)), ("d", Value::Null)]);
        assert_eq!(t.rows(), 3);
        assert_eq!(t.column("a"), Some(&Column::Float(vec![Some(1.0), Some(2.5), Some(3.0)])));
        assert_eq!(t.column("b"), Some(&Column::Text(vec![Some("x".into()), None, Some("7".into())])));
        assert_eq!(t.column("c"), Some(&Column::Bool(vec![None, Some(true), None])), "nulls before it appeared");
        assert_eq!(t.column("d"), Some(&Column::Empty(3)));
        let names: Vec<&str> = t.columns().map(|(n, _)| n).collect();
        assert_eq!(names, ["a", "b", "c", "d"], "in the order they appeared");
        let mut u = Table::new();
        u.push([("e", Value::Int(9))]);
        u.append(&t);
        assert_eq!(u.rows(), 4);
        assert_eq!(u.column("e"), Some(&Column::Int(vec![Some(9), None, None, None])));
        assert_eq!(u.column("a"), Some(&Column::Float(vec![None, Some(1.0), Some(2.5), Some(3.0)])));
    }

    #[test]
    fn json_values_become_cells() {
        let v: serde_json::Value = serde_json::json!({"n": 3, "f": 0.5, "b": false, "s": "x", "l": [1, 2], "z": null});
        let cell = |k: &str| Value::from_json(&v[k]);
        assert_eq!(cell("n"), Value::Int(3));
        assert_eq!(cell("f"), Value::Float(0.5));
        assert_eq!(cell("b"), Value::Bool(false));
        assert_eq!(cell("s"), Value::Text("x".into()));
        assert_eq!(cell("l"), Value::Text("[1,2]".into()));
        assert_eq!(cell("z"), Value::Null);
    }
}
