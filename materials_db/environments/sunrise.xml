<?xml version="1.0" encoding="UTF-8"?>
<environment id="sunrise" name="Sunrise" file="hdri/sunrise.exr" intensity="1" tags="day outdoor sunrise"/>
