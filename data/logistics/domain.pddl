; A small logistics domain for EVOLT's PDDL import and export: two trucks
; drive between four locations, burning fuel by the distance, and carry
; packages whose weight adds to the truck's load. `evolt import pddl` turns
; it and the *.trajectory files beside it into states.pl, actions.pl and
; domain.pl; expected-lifted.pl is the theory that lifting should learn.
(define (domain logistics-fuel)
  (:requirements :strips :typing :numeric-fluents)
  (:types truck location package - object)
  (:predicates
    (at ?t - truck ?l - location)
    (pkg-at ?p - package ?l - location)
    (in ?p - package ?t - truck)
    (road ?from ?to - location))
  (:functions
    (fuel ?t - truck)
    (current_load ?t - truck)
    (weight ?p - package)
    (distance ?from ?to - location)
    (fuel-used))

  (:action drive
    :parameters (?t - truck ?from ?to - location)
    :precondition (and (at ?t ?from) (road ?from ?to)
                       (>= (fuel ?t) (distance ?from ?to)))
    :effect (and (not (at ?t ?from)) (at ?t ?to)
                 (decrease (fuel ?t) (distance ?from ?to))
                 (increase (fuel-used) (distance ?from ?to))))

  (:action load
    :parameters (?p - package ?t - truck ?l - location)
    :precondition (and (at ?t ?l) (pkg-at ?p ?l))
    :effect (and (not (pkg-at ?p ?l)) (in ?p ?t)
                 (increase (current_load ?t) (weight ?p))))

  (:action unload
    :parameters (?p - package ?t - truck ?l - location)
    :precondition (and (at ?t ?l) (in ?p ?t))
    :effect (and (not (in ?p ?t)) (pkg-at ?p ?l)
                 (decrease (current_load ?t) (weight ?p))))

  (:action refuel
    :parameters (?t - truck ?l - location)
    :precondition (at ?t ?l)
    :effect (increase (fuel ?t) 10)))
