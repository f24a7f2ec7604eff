//! Building a [`Scene`] in code, by name: materials and solids are declared once
//! under a name and used by it, and the builder keeps the material table and the
//! surface tags in step.
//!
//! ```
//! use rt_geom::{Shape, Sphere, Transform};
//! use rt_math::DVec3;
//! use rt_optics::{Camera, Light, Material, Rgb, SceneBuilder};
//!
//! let mut b = SceneBuilder::new();
//! b.material("red", Material::matte(Rgb::new(0.6, 0.2, 0.2)))?;
//! b.material("chrome", Material::mirror(Rgb::splat(0.9)))?;
//! b.shape("ball", Shape::Sphere(Sphere::new(DVec3::ZERO, 1.0)), "red")?;
//! b.object_at("ball", Transform::translate(DVec3::new(-1.5, 0.0, -6.0)))?;
//! b.object_with("ball", "chrome", Transform::translate(DVec3::new(1.5, 0.0, -6.0)))?;
//! b.light(Light::Point { position: DVec3::new(0.0, 5.0, 0.0), colour: Rgb::ONE });
//! b.camera(Camera::Zoom { zoom: 1.0 });
//! let scene = b.build();
//! assert_eq!(scene.geometry.len(), 2);
//! # Ok::<(), rt_optics::BuildError>(())
//! ```

use crate::{Camera, Environment, Light, Lights, Material, Rgb, Scene, TraceOptions};
use rt_geom::{Aggregate, Shape, Solid, SurfaceTag, Transform};
use std::collections::HashMap;

/// What a [`SceneBuilder`] refuses: a name used twice, or one never declared.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BuildError {
    /// A material of this name was declared already.
    DuplicateMaterial(String),
    /// A solid of this name was declared already.
    DuplicateSolid(String),
    /// No material of this name was declared.
    UnknownMaterial(String),
    /// No solid of this name was declared.
    UnknownSolid(String),
}

impl std::fmt::Display for BuildError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BuildError::DuplicateMaterial(n) => write!(f, "material `{n}` is declared twice"),
            BuildError::DuplicateSolid(n) => write!(f, "solid `{n}` is declared twice"),
            BuildError::UnknownMaterial(n) => write!(f, "no material is named `{n}`"),
            BuildError::UnknownSolid(n) => write!(f, "no solid is named `{n}`"),
        }
    }
}

impl std::error::Error for BuildError {}

/// A named solid: its geometry, with the material it was declared with.
#[derive(Clone, Debug)]
struct Named {
    /// The shape, where the solid is one (so that [`SceneBuilder::object_with`] can
    /// give it another material).
    shape: Option<Shape>,
    solid: Solid,
}

/// Builds a [`Scene`] from named materials and solids (see the module docs).
#[derive(Clone, Debug)]
pub struct SceneBuilder {
    materials: Vec<Material>,
    material_tags: HashMap<String, SurfaceTag>,
    solids: HashMap<String, Named>,
    objects: Vec<Solid>,
    lights: Vec<Light>,
    background: Rgb,
    environment: Option<Environment>,
    sky_light_samples: u32,
    camera: Camera,
    options: TraceOptions,
}

impl Default for SceneBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl SceneBuilder {
    /// An empty scene: no materials, solids or lights, a black background, the zoom
    /// camera at zoom 1 and the default [`TraceOptions`].
    pub fn new() -> Self {
        Self {
            materials: Vec::new(),
            material_tags: HashMap::new(),
            solids: HashMap::new(),
            objects: Vec::new(),
            lights: Vec::new(),
            background: Rgb::ZERO,
            environment: None,
            sky_light_samples: 0,
            camera: Camera::Zoom { zoom: 1.0 },
            options: TraceOptions::default(),
        }
    }

    /// Declares material `name`, and gives the surface tag that stands for it (for
    /// solids made by hand, such as set operations of leaves).
    ///
    /// # Errors
    ///
    /// [`BuildError::DuplicateMaterial`] if `name` is taken.
    pub fn material(&mut self, name: &str, material: Material) -> Result<SurfaceTag, BuildError> {
        if self.material_tags.contains_key(name) {
            return Err(BuildError::DuplicateMaterial(name.to_owned()));
        }
        let tag = self.materials.len() as SurfaceTag;
        self.materials.push(material);
        self.material_tags.insert(name.to_owned(), tag);
        Ok(tag)
    }

    /// The surface tag of material `name`.
    ///
    /// # Errors
    ///
    /// [`BuildError::UnknownMaterial`] if there is none of that name.
    pub fn tag(&self, name: &str) -> Result<SurfaceTag, BuildError> {
        self.material_tags
            .get(name)
            .copied()
            .ok_or_else(|| BuildError::UnknownMaterial(name.to_owned()))
    }

    /// Declares solid `name`: `shape` made of material `material`. Nothing is in the
    /// scene until an object places it.
    ///
    /// # Errors
    ///
    /// An unknown material, or a solid name taken.
    pub fn shape(&mut self, name: &str, shape: Shape, material: &str) -> Result<(), BuildError> {
        let tag = self.tag(material)?;
        self.declare(
            name,
            Named {
                solid: Solid::leaf(shape.clone(), tag),
                shape: Some(shape),
            },
        )
    }

    /// Declares solid `name` as any solid (a set operation, a group, a mesh), whose
    /// leaves carry tags from [`SceneBuilder::material`] or [`SceneBuilder::tag`].
    ///
    /// # Errors
    ///
    /// [`BuildError::DuplicateSolid`] if `name` is taken.
    pub fn solid(&mut self, name: &str, solid: Solid) -> Result<(), BuildError> {
        self.declare(name, Named { shape: None, solid })
    }

    fn declare(&mut self, name: &str, named: Named) -> Result<(), BuildError> {
        if self.solids.contains_key(name) {
            return Err(BuildError::DuplicateSolid(name.to_owned()));
        }
        self.solids.insert(name.to_owned(), named);
        Ok(())
    }

    /// The solid declared as `name`.
    ///
    /// # Errors
    ///
    /// [`BuildError::UnknownSolid`] if there is none of that name.
    pub fn solid_named(&self, name: &str) -> Result<Solid, BuildError> {
        self.named(name).map(|n| n.solid.clone())
    }

    fn named(&self, name: &str) -> Result<&Named, BuildError> {
        self.solids
            .get(name)
            .ok_or_else(|| BuildError::UnknownSolid(name.to_owned()))
    }

    /// Places solid `name` in the scene where it was declared.
    ///
    /// # Errors
    ///
    /// [`BuildError::UnknownSolid`].
    pub fn object(&mut self, name: &str) -> Result<(), BuildError> {
        let solid = self.solid_named(name)?;
        self.objects.push(solid);
        Ok(())
    }

    /// Places solid `name` in the scene moved by `transform`. Copies share their
    /// geometry (a mesh placed many times keeps one set of triangles).
    ///
    /// # Errors
    ///
    /// [`BuildError::UnknownSolid`].
    pub fn object_at(&mut self, name: &str, transform: Transform) -> Result<(), BuildError> {
        let solid = self.solid_named(name)?;
        self.objects.push(solid.transformed(transform));
        Ok(())
    }

    /// Places the shape declared as `name` in the scene, moved by `transform`, made
    /// of material `material` instead of its own.
    ///
    /// # Errors
    ///
    /// An unknown solid or material, or a solid not declared by
    /// [`SceneBuilder::shape`] (only a single shape has one material to replace):
    /// reported as [`BuildError::UnknownSolid`].
    pub fn object_with(
        &mut self,
        name: &str,
        material: &str,
        transform: Transform,
    ) -> Result<(), BuildError> {
        let tag = self.tag(material)?;
        let shape = self
            .named(name)?
            .shape
            .clone()
            .ok_or_else(|| BuildError::UnknownSolid(format!("{name} (as a single shape)")))?;
        self.objects
            .push(Solid::leaf(shape, tag).transformed(transform));
        Ok(())
    }

    /// Adds a light.
    pub fn light(&mut self, light: Light) -> &mut Self {
        self.lights.push(light);
        self
    }

    /// Sets the camera.
    pub fn camera(&mut self, camera: Camera) -> &mut Self {
        self.camera = camera;
        self
    }

    /// Sets what a ray that meets nothing sees.
    pub fn background(&mut self, colour: Rgb) -> &mut Self {
        self.background = colour;
        self
    }

    /// Sets the sky that rays meeting nothing see, in place of the background
    /// ([`Scene::environment`]); with `light_samples > 0` it also lights matte
    /// surfaces through that many directions, added after the other lights when the
    /// scene is built ([`Environment::lights`]: about `light_samples / 2` shadow rays
    /// per matte hit).
    pub fn environment(&mut self, sky: Environment, light_samples: u32) -> &mut Self {
        self.environment = Some(sky);
        self.sky_light_samples = light_samples;
        self
    }

    /// Sets the recursion limits and media.
    pub fn options(&mut self, options: TraceOptions) -> &mut Self {
        self.options = options;
        self
    }

    /// The scene, with its objects in the order they were placed and its shadow
    /// culling prepared ([`Scene::prepare_shadows`]).
    pub fn build(self) -> Scene {
        let sky_lights = match &self.environment {
            Some(sky) => sky.lights(self.sky_light_samples),
            None => Vec::new(),
        };
        let mut scene = Scene {
            geometry: Aggregate::new(self.objects),
            materials: self.materials,
            lights: Lights::from(self.lights).with_sky(sky_lights),
            background: self.background,
            environment: self.environment,
            camera: self.camera,
            options: self.options,
        };
        scene.prepare_shadows();
        scene
    }
}
