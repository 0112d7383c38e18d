//! The `<ModelVariables>` of a `modelDescription.xml` read with quick-xml, independently of
//! the `fmi` crate's parser: FMI 2.0's `<ScalarVariable>`s (attributes on it, a type element
//! inside) and FMI 3.0's typed variable elements (`<Float64 name=... start=.../>`: one element
//! with both kinds of attributes, split by [`FMI3_VARIABLE_ATTRIBUTES`]).
//!
//! `fmi-schema` 0.8 keeps no attributes of `<Enumeration>` (and `<String>`) variables
//! (docs/design/fmi2-export.md §11), so what the XML declares for them, `start` above all, is read here.
//! Every attribute is kept as written; nothing is defaulted.

use std::collections::BTreeMap;

use quick_xml::{
    Reader, XmlVersion,
    events::{BytesStart, Event},
};

use crate::slave::VarKind;

/// Attribute names and values, as written.
type Attributes = BTreeMap<String, String>;
/// A type element (`<Real>`, `<Enumeration>`, ...) and its attributes.
type TypeElement = (VarKind, Attributes);

/// One `<ScalarVariable>` (FMI 2.0) or variable element (FMI 3.0) as written in the XML.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct XmlVariable {
    pub name: String,
    pub value_reference: u32,
    /// The attributes of `<ScalarVariable>` (`causality`, `variability`, `initial`, ...); FMI
    /// 3.0: those of the variable element named in [`FMI3_VARIABLE_ATTRIBUTES`].
    pub attributes: BTreeMap<String, String>,
    /// The type element (FMI 3.0: `Float64` is Real, `Int32` Integer).
    pub kind: VarKind,
    /// The attributes of the type element (`start`, `min`, `unit`, `declaredType`, ...); FMI
    /// 3.0: the variable element's other attributes.
    pub type_attributes: BTreeMap<String, String>,
}

/// The attributes of an FMI 3.0 variable element that FMI 2.0 writes on `<ScalarVariable>`
/// (and the other FMI 3.0 attributes of the variable itself, not of its type): they go to
/// [`XmlVariable::attributes`], the rest (`start`, `unit`, `min`, `declaredType`, ...) to
/// [`XmlVariable::type_attributes`].
pub const FMI3_VARIABLE_ATTRIBUTES: [&str; 10] = [
    "name",
    "valueReference",
    "description",
    "causality",
    "variability",
    "initial",
    "canHandleMultipleSetPerTimeInstant",
    "clocks",
    "intermediateUpdate",
    "previous",
];

impl XmlVariable {
    /// The `start` attribute of the type element, as written.
    pub fn start(&self) -> Option<&str> {
        self.type_attributes.get("start").map(String::as_str)
    }

    /// A `<ScalarVariable>` attribute (`causality`, `variability`, `initial`, ...), as
    /// written (`None` when absent: no default is applied).
    pub fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes.get(name).map(String::as_str)
    }
}

fn attributes(e: &BytesStart<'_>) -> Result<Attributes, String> {
    e.attributes()
        .map(|a| {
            let a = a.map_err(|e| format!("bad attribute: {e}"))?;
            let key = a.key.as_ref().to_owned();
            let value = a
                .normalized_value(XmlVersion::Explicit1_0)
                .map_err(|e| format!("attribute `{key}`: {e}"))?;
            Ok((key, value.into_owned()))
        })
        .collect()
}

fn kind(element: &str) -> Option<VarKind> {
    Some(match element {
        "Real" => VarKind::Real,
        "Integer" => VarKind::Integer,
        "Enumeration" => VarKind::Enumeration,
        "Boolean" => VarKind::Boolean,
        "String" => VarKind::String,
        _ => return None,
    })
}

/// The FMI 3.0 variable elements this master reads (the types of FMI 2.0's tables).
fn fmi3_kind(element: &str) -> Option<VarKind> {
    Some(match element {
        "Float64" => VarKind::Real,
        "Int32" => VarKind::Integer,
        "Enumeration" => VarKind::Enumeration,
        "Boolean" => VarKind::Boolean,
        "String" => VarKind::String,
        _ => return None,
    })
}

/// The variables of a `modelDescription.xml`, in document order: FMI 2.0's
/// `<ScalarVariable>`s, or FMI 3.0's variable elements of the types [`VarKind`] names
/// (`Float64`, `Int32`, `Enumeration`, `Boolean`, `String`; the others are skipped).
pub fn scalar_variables(xml: &str) -> Result<Vec<XmlVariable>, String> {
    let mut reader = Reader::from_str(xml);
    let mut out = Vec::new();
    // Inside `<ModelVariables>`: the depth of the open elements below it (0: its children).
    let mut model_variables: Option<usize> = None;
    // The variable being read: its attributes, then its type element.
    let mut current: Option<(Attributes, Option<TypeElement>)> = None;
    let finish = |attrs: Attributes, ty: Option<TypeElement>| -> Result<XmlVariable, String> {
        let name = attrs
            .get("name")
            .cloned()
            .ok_or("a ScalarVariable without a name")?;
        let value_reference = attrs
            .get("valueReference")
            .ok_or_else(|| format!("{name}: no valueReference"))?
            .parse()
            .map_err(|e| format!("{name}: valueReference: {e}"))?;
        let (kind, type_attributes) = ty.ok_or_else(|| format!("{name}: no type element"))?;
        Ok(XmlVariable {
            name,
            value_reference,
            attributes: attrs,
            kind,
            type_attributes,
        })
    };
    loop {
        let event = reader
            .read_event()
            .map_err(|e| format!("at byte {}: {e}", reader.error_position()))?;
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let is_empty = matches!(event, Event::Empty(_));
                let local = e.local_name();
                let fmi3 = match (model_variables, current.is_none()) {
                    (Some(0), true) => fmi3_kind(local.as_ref()),
                    _ => None,
                };
                match model_variables.as_mut() {
                    Some(depth) if !is_empty => *depth += 1,
                    None if local.as_ref() == "ModelVariables" && !is_empty => {
                        model_variables = Some(0);
                    }
                    _ => {}
                }
                if let Some(kind) = fmi3 {
                    let (attrs, type_attrs): (Attributes, Attributes) = attributes(e)?
                        .into_iter()
                        .partition(|(k, _)| FMI3_VARIABLE_ATTRIBUTES.contains(&k.as_str()));
                    out.push(finish(attrs, Some((kind, type_attrs)))?);
                } else if local.as_ref() == "ScalarVariable" {
                    if current.is_some() {
                        return Err("nested ScalarVariable".into());
                    }
                    let attrs = attributes(e)?;
                    if is_empty {
                        out.push(finish(attrs, None)?);
                    } else {
                        current = Some((attrs, None));
                    }
                } else if let (Some((_, ty)), Some(k)) = (current.as_mut(), kind(local.as_ref())) {
                    if ty.is_some() {
                        return Err("a ScalarVariable with two type elements".into());
                    }
                    *ty = Some((k, attributes(e)?));
                }
            }
            Event::End(ref e) => {
                model_variables = match model_variables {
                    Some(0) => None,
                    Some(depth) => Some(depth - 1),
                    None => None,
                };
                if e.local_name().as_ref() == "ScalarVariable" {
                    let (attrs, ty) = current.take().ok_or("unbalanced </ScalarVariable>")?;
                    out.push(finish(attrs, ty)?);
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_every_type_and_its_attributes() {
        let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0">
  <TypeDefinitions>
    <SimpleType name="E"><Enumeration><Item name="a" value="1"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="7" causality="input" variability="continuous">
      <Real unit="rad" start="0.5235987755982988"/>
    </ScalarVariable>
    <ScalarVariable name="mode" valueReference="30" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="E" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="n" valueReference="42" description="a &gt; b"><Integer min="3" start="3"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="8"><Real/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;
        let vars = scalar_variables(xml).unwrap();
        assert_eq!(vars.len(), 4);
        assert_eq!(
            (vars[0].name.as_str(), vars[0].value_reference, vars[0].kind),
            ("x", 7, VarKind::Real)
        );
        assert_eq!(
            vars[0].start().unwrap().parse::<f64>().unwrap(),
            std::f64::consts::PI / 6.0
        );
        assert_eq!(vars[0].attribute("causality"), Some("input"));
        assert_eq!(vars[1].kind, VarKind::Enumeration);
        assert_eq!(vars[1].start(), Some("1"));
        assert_eq!(vars[1].type_attributes["declaredType"], "E");
        assert_eq!(vars[1].attribute("variability"), Some("fixed"));
        assert_eq!(vars[2].attribute("description"), Some("a > b"));
        assert_eq!(vars[2].type_attributes["min"], "3");
        assert_eq!(
            (vars[3].start(), vars[3].attribute("initial")),
            (None, None)
        );
    }

    /// FMI 3.0: the typed elements, their attributes split as FMI 2.0 writes them; the
    /// children of a variable (`<Dimension>`, `<Start>`) and the types of `<TypeDefinitions>`
    /// are not variables.
    #[test]
    fn reads_fmi3_variables() {
        let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0">
  <TypeDefinitions>
    <Float64Type name="Angle" unit="rad"/>
    <EnumerationType name="E"><Item name="a" value="1"/></EnumerationType>
  </TypeDefinitions>
  <ModelVariables>
    <Float64 name="time" valueReference="1000" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="7" causality="input" declaredType="Angle" start="0.5235987755982988"/>
    <Int32 name="n" valueReference="42" causality="parameter" variability="fixed" initial="exact" min="3" start="3"/>
    <Enumeration name="mode" valueReference="30" declaredType="E" start="1"/>
    <String name="s" valueReference="50"><Start value="abc"/></String>
    <Float32 name="f" valueReference="60"/>
    <Boolean name="b" valueReference="61" start="true"/>
  </ModelVariables>
  <ModelStructure><Output valueReference="7"/></ModelStructure>
</fmiModelDescription>"#;
        let vars = scalar_variables(xml).unwrap();
        let names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["time", "x", "n", "mode", "s", "b"]);
        assert_eq!(vars[0].attribute("causality"), Some("independent"));
        assert_eq!((vars[1].value_reference, vars[1].kind), (7, VarKind::Real));
        assert_eq!(
            vars[1].start().unwrap().parse::<f64>().unwrap(),
            std::f64::consts::PI / 6.0
        );
        assert_eq!(vars[1].type_attributes["declaredType"], "Angle");
        assert!(!vars[1].type_attributes.contains_key("causality"));
        assert_eq!(vars[2].kind, VarKind::Integer);
        assert_eq!(vars[2].attribute("initial"), Some("exact"));
        assert_eq!(vars[2].type_attributes["min"], "3");
        assert_eq!(
            (vars[3].kind, vars[3].start()),
            (VarKind::Enumeration, Some("1"))
        );
        assert_eq!(vars[4].kind, VarKind::String);
        assert_eq!(
            (vars[5].kind, vars[5].start()),
            (VarKind::Boolean, Some("true"))
        );
    }

    #[test]
    fn rejects_a_variable_without_a_type() {
        let xml = r#"<m><ModelVariables><ScalarVariable name="x" valueReference="1"/></ModelVariables></m>"#;
        assert!(
            scalar_variables(xml)
                .unwrap_err()
                .contains("no type element")
        );
    }
}
