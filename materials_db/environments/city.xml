<?xml version="1.0" encoding="UTF-8"?>
<environment id="city" name="City" file="hdri/city.exr" intensity="1" tags="day outdoor urban"/>
