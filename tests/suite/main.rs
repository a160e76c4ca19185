mod aero;
mod cases;
mod trim;
