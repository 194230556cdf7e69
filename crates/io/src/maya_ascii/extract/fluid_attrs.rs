//! Which fluidShape attributes nimbus reads, which it knows and ignores (and why), and their vector names.

use super::*;

pub(super) const FLUID_VEC3: [(&str, &str, [&str; 3], [&str; 3]); 8] = [
    (
        "transparency",
        "t",
        ["transparencyR", "transparencyG", "transparencyB"],
        ["tr", "tg", "tb"],
    ),
    (
        "directionalLight",
        "dl",
        [
            "directionalLightX",
            "directionalLightY",
            "directionalLightZ",
        ],
        ["dlx", "dly", "dlz"],
    ),
    (
        "lightColor",
        "lco",
        ["lightColorR", "lightColorG", "lightColorB"],
        ["lcor", "lcog", "lcob"],
    ),
    (
        "ambientColor",
        "ambc",
        ["ambientColorR", "ambientColorG", "ambientColorB"],
        ["ambr", "ambg", "ambb"],
    ),
    (
        "velocityScale",
        "vsc",
        ["velocityScaleX", "velocityScaleY", "velocityScaleZ"],
        ["vsx", "vsy", "vsz"],
    ),
    (
        "resolution",
        "res",
        ["resolutionW", "resolutionH", "resolutionD"],
        ["rw", "rh", "rd"],
    ),
    (
        "dimensions",
        "dim",
        ["dimensionsW", "dimensionsH", "dimensionsD"],
        ["dw", "dh", "dd"],
    ),
    (
        "dynamicOffset",
        "dof",
        ["dynamicOffsetX", "dynamicOffsetY", "dynamicOffsetZ"],
        ["dofx", "dofy", "dofz"],
    ),
];

pub(super) const TEXTURE_VEC3: [(&str, &str, [&str; 3], [&str; 3]); 4] = [
    (
        "textureScale",
        "txsc",
        ["textureScaleX", "textureScaleY", "textureScaleZ"],
        ["tscx", "tscy", "tscz"],
    ),
    (
        "textureOrigin",
        "tor",
        ["textureOriginX", "textureOriginY", "textureOriginZ"],
        ["torx", "tory", "torz"],
    ),
    (
        "textureRotate",
        "",
        ["textureRotateX", "textureRotateY", "textureRotateZ"],
        ["", "", ""],
    ),
    (
        "implodeCenter",
        "imc",
        ["implodeCenterX", "implodeCenterY", "implodeCenterZ"],
        ["imx", "imy", "imz"],
    ),
];

/// Why a fluidShape attribute is not used, for the ones nimbus knows.
pub(super) fn fluid_ignored(name: &str) -> Option<&'static str> {
    Some(match name {
        // simulation
        "bndx"
        | "bndy"
        | "bndz"
        | "boundaryX"
        | "boundaryY"
        | "boundaryZ"
        | "vsw"
        | "velocitySwirl"
        | "buo"
        | "buoyancy"
        | "resp"
        | "reactionSpeed"
        | "fuit"
        | "fuelIgnitionTemp"
        | "mxrt"
        | "maxReactionTemp"
        | "afrt"
        | "airFuelRatio"
        | "hre"
        | "heatReleased"
        | "lre"
        | "lightReleased"
        | "dsb"
        | "densityBuoyancy"
        | "dds"
        | "densityDissipation"
        | "tst"
        | "turbulenceStrength"
        | "srs"
        | "simulationRateScale"
        | "densityDiffusion"
        | "densityPressure"
        | "densityPressureThreshold"
        | "densityNoise"
        | "densityTension"
        | "tensionForce"
        | "densityGradientForce"
        | "velocityDamp"
        | "velocityNoise"
        | "turbulenceFrequency"
        | "turbulenceSpeed"
        | "turbulenceRes"
        | "temperatureDissipation"
        | "temperatureDiffusion"
        | "temperatureTurbulence"
        | "temperatureNoise"
        | "temperaturePressure"
        | "temperaturePressureThreshold"
        | "fuelDissipation"
        | "fuelDiffusion"
        | "gravity"
        | "viscosity"
        | "friction"
        | "mass"
        | "startFrame"
        | "solver"
        | "solverQuality"
        | "gridInterpolator"
        | "highDetailSolve"
        | "substeps"
        | "forwardAdvection"
        | "conserveMass"
        | "emitInSubsteps"
        | "autoResize"
        | "fce"
        | "fieldData"
        | "eml"
        | "emissionList"
        | "inh"
        | "ifl"
        | "sti"
        | "sd" => SIMULATION,
        "cti" | "currentTime" => "simulation time (drives Maya's solver)",
        "cdns"
        | "cacheDensity"
        | "cvel"
        | "cacheVelocity"
        | "ctmp"
        | "cacheTemperature"
        | "ccol"
        | "cacheColor"
        | "crea"
        | "cacheReaction"
        | "catc"
        | "cacheTextureCoordinates"
        | "cacheFalloff"
        | "playFromCache"
        | "pfc" => CACHE_SETTING,
        "hss" | "hardwareSelfShadow" | "bod" | "boundaryDraw" | "shadedDisplay"
        | "opacityPreviewGain" | "slicesPerVoxel" | "voxelQuality" | "drawSubVolume"
        | "velocityDraw" | "densityDraw" | "drawHeads" => VIEWPORT,
        "gi" | "glowIntensity" => "glow is a post-process, not rendered",
        "spc" | "specularColor" | "csp" | "cosinePower" => "specular highlights are not rendered",
        "env" | "environment" => "the environment reflection ramp is not rendered",
        "mom" | "matteOpacityMode" | "mog" | "matteOpacity" => {
            "matte opacity (compositing) is not rendered"
        }
        "srr" | "surfaceRender" | "srt" | "surfaceThreshold" | "stl" | "surfaceTolerance"
        | "ssf" | "softSurface" | "rei" | "refractiveIndex" => {
            "the surface render mode is not rendered"
        }
        "hfld" | "heightField" => "height-field display is not rendered",
        "smpm" | "sampleMethod" | "ctl" | "contrastTolerance" => {
            "Maya's sampling controls (nimbus samples by quality)"
        }
        "vis"
        | "primaryVisibility"
        | "vir"
        | "visibleInReflections"
        | "vif"
        | "visibleInRefractions"
        | "mb"
        | "motionBlur"
        | "smo"
        | "smoothShading"
        | "volumeSamplesOverride"
        | "volumeSamples" => "render flag not applied by nimbus",
        "io" | "intermediateObject" => "intermediate object flag not used",
        "lightType" | "pointLight" | "pointLightX" | "pointLightY" | "pointLightZ"
        | "pointLightDecay" | "ambientDiffusion" => {
            "built-in light option nimbus does not model (directional built-in light only)"
        }
        _ => return None,
    })
}

pub(super) fn grid_channel(name: &str) -> Option<Channel> {
    // long names are Maya's; the short ones are guesses (unsure)
    Some(match name {
        "density" | "dns" | "dens" => Channel::Density,
        "temperature" | "tmp" | "temp" => Channel::Temperature,
        "fuel" | "fue" => Channel::Fuel,
        "velocity" | "vel" => Channel::Velocity,
        "pressure" | "prs" | "pres" => Channel::Pressure,
        _ => return None,
    })
}
