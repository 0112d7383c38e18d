//! The `<ModelVariables>` of a `modelDescription.xml` read with quick-xml, independently of
//! the `fmi` crate's parser.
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

/// One `<ScalarVariable>` as written in the XML.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct XmlVariable {
    pub name: String,
    pub value_reference: u32,
    /// The attributes of `<ScalarVariable>` (`causality`, `variability`, `initial`, ...).
    pub attributes: BTreeMap<String, String>,
    /// The type element.
    pub kind: VarKind,
    /// The attributes of the type element (`start`, `min`, `unit`, `declaredType`, ...).
    pub type_attributes: BTreeMap<String, String>,
}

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

/// The `<ScalarVariable>`s of a `modelDescription.xml`, in document order.
pub fn scalar_variables(xml: &str) -> Result<Vec<XmlVariable>, String> {
    let mut reader = Reader::from_str(xml);
    let mut out = Vec::new();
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
                if local.as_ref() == "ScalarVariable" {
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
            Event::End(ref e) if e.local_name().as_ref() == "ScalarVariable" => {
                let (attrs, ty) = current.take().ok_or("unbalanced </ScalarVariable>")?;
                out.push(finish(attrs, ty)?);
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
